# Tests mirror the library's tree (../shared/STYLE.md sec. 8); end-to-end tests in e2e/.
set(SILHOUETTE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "The shared public data sets (read-only, never copied into the repository)")

# silhouette_test(NAME SOURCES ... DEPS ...)
function(silhouette_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
      SILHOUETTE_SHARED_DATA="${SILHOUETTE_SHARED_DATA}"
      SILHOUETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SILHOUETTE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir core scan floor range_image contours descriptors classify detect synth stereo)
  add_subdirectory(${dir})
endforeach()
if(SILHOUETTE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SILHOUETTE_BUILD_SERVICE)
  add_subdirectory(model_store)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(e2e)
  if(SILHOUETTE_ROS_BUILT)
    add_subdirectory(ros)
  endif()
endif()
