# Wire types (protobuf + gRPC stubs) and their translation to library types.
set(GRPC_CPP_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)

set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR})
set(GEN_SRCS)
foreach(stem silhouette/v1/silhouette grpc/health/v1/health)
  set(outs ${GEN_DIR}/${stem}.pb.cc ${GEN_DIR}/${stem}.pb.h
           ${GEN_DIR}/${stem}.grpc.pb.cc ${GEN_DIR}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${Protobuf_PROTOC_EXECUTABLE}
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${GEN_DIR} --grpc_out=${GEN_DIR}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.proto
    COMMENT "protoc ${stem}.proto")
  list(APPEND GEN_SRCS ${outs})
endforeach()

add_library(silhouette_proto STATIC ${GEN_SRCS})
target_include_directories(silhouette_proto PUBLIC ${GEN_DIR})
target_link_libraries(silhouette_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to warn about.
target_compile_options(silhouette_proto PRIVATE -w)

add_library(silhouette_proto_convert STATIC convert.cc stereo_convert.cc)
target_include_directories(silhouette_proto_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_proto_convert PUBLIC silhouette_proto silhouette_detect
  silhouette_stereo_recognise opencv_imgcodecs opencv_imgproc)
