# Command-line tools beside the service. silhouette-sim: generated scans.
find_package(CLI11 CONFIG REQUIRED)
add_executable(silhouette-sim sim/sim_main.cc)
target_include_directories(silhouette-sim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette-sim PRIVATE silhouette_synth CLI11::CLI11)
