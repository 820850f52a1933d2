cmake_minimum_required(VERSION 3.25)
project(silhouette VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SILHOUETTE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SILHOUETTE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SILHOUETTE_BUILD_SERVICE "Build proto, server, client, model store" ON)
# The scan simulator and the evaluations (Embree, tinyobjloader, giflib); the server's
# container image leaves them out.
option(SILHOUETTE_BUILD_TOOLS "Build silhouette-sim and silhouette-eval" ON)

add_compile_options(-Wall -Wextra)

# Sanitizers for the whole tree (scripts/run-sanitizers.sh): e.g.
# -DSILHOUETTE_SANITIZE=address,undefined. Undefined behaviour aborts (no recovery), so
# a test that triggers it fails.
set(SILHOUETTE_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
# libFuzzer targets in fuzz/ (clang only).
option(SILHOUETTE_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
if(SILHOUETTE_SANITIZE)
  add_compile_options(-fsanitize=${SILHOUETTE_SANITIZE} -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SILHOUETTE_SANITIZE})
endif()
if(SILHOUETTE_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SILHOUETTE_BUILD_FUZZERS needs clang (CXX=clang++)")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc ml imgcodecs shape calib3d)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_library(LZF_LIBRARY NAMES lzf REQUIRED)
find_path(LZF_INCLUDE_DIR NAMES lzf.h PATH_SUFFIXES liblzf REQUIRED)

# silhouette_library(NAME SOURCES ... DEPS ...): one CMake target per pipeline stage.
function(silhouette_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(silhouette)
if(SILHOUETTE_BUILD_SERVICE)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  add_subdirectory(proto)
  add_subdirectory(model_store)
  add_subdirectory(server)
  add_subdirectory(client)
endif()
if(SILHOUETTE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(SILHOUETTE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(SILHOUETTE_BUILD_SERVICE)
  add_subdirectory(fuzz)
endif()
if(SILHOUETTE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
