# Fuzzing: every scan reader, the image decoders and the conversion of request
# messages into library types. Each fuzz_<x>.cc defines LLVMFuzzerTestOneInput and is
# built twice:
#  - replay_<x> (every build): replay_main.cc runs it on the committed seed corpus
#    (corpus/<x>/, written by silhouette-fuzz-corpus) and on regressions/<x>/ (inputs
#    that once crashed), as the CTest test fuzz_replay_<x>;
#  - <x> with libFuzzer (clang, -DSILHOUETTE_BUILD_FUZZERS=ON; scripts/run-sanitizers.sh
#    runs each for a bounded time under ASan and UBSan).
set(targets fuzz_read_3dtk fuzz_read_pcd fuzz_read_ply fuzz_read_kitti fuzz_decode_image
    fuzz_convert_requests)
set(deps_fuzz_read_3dtk silhouette_scan)
set(deps_fuzz_read_pcd silhouette_scan)
set(deps_fuzz_read_ply silhouette_scan)
set(deps_fuzz_read_kitti silhouette_scan)
set(deps_fuzz_decode_image silhouette_proto_convert)
set(deps_fuzz_convert_requests silhouette_grpc_front)

add_executable(silhouette-fuzz-corpus make_corpus.cc)
target_include_directories(silhouette-fuzz-corpus PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette-fuzz-corpus PRIVATE silhouette_proto_convert silhouette_scan)

# Coverage feedback from the code the targets parse with (fuzz_decode_image's decoders
# are OpenCV's, not instrumented); the rest of the tree is built as usual.
if(SILHOUETTE_BUILD_FUZZERS)
  foreach(lib silhouette_scan silhouette_proto_convert silhouette_grpc_front
          silhouette_service_core)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

foreach(name ${targets})
  string(REPLACE "fuzz_" "replay_" replay ${name})
  add_executable(${replay} ${name}.cc replay_main.cc)
  target_include_directories(${replay} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${replay} PRIVATE ${deps_${name}})
  if(SILHOUETTE_BUILD_TESTS)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    add_test(NAME fuzz_replay_${name}
             COMMAND ${replay} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  if(SILHOUETTE_BUILD_FUZZERS)
    add_executable(${name} ${name}.cc)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${deps_${name}})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
