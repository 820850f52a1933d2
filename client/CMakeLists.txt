# The `silhouette` command-line client.
find_package(CLI11 CONFIG REQUIRED)
add_executable(silhouette client_main.cc client_common.cc annotate.cc stereo_commands.cc
  stereo_annotate.cc class_commands.cc store_commands.cc range_commands.cc)
target_include_directories(silhouette PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette PRIVATE silhouette_proto_convert silhouette_scan CLI11::CLI11
  opencv_imgproc opencv_imgcodecs)

# The Python package (client/python): its wheel, built by the package's own PEP 517
# backend (no package index), with the stubs generated from proto/ at build time.
add_subdirectory(python)
