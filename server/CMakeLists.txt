# The service core (server/core/: no gRPC) and the gRPC front end over it (server/grpc/);
# main.cc and the allocator here.
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# Debian's prometheus-cpp-dev: the metrics registry and the pull (HTTP) exposer.
find_package(prometheus-cpp CONFIG REQUIRED)

add_library(silhouette_service_core STATIC core/service_core.cc core/example_marking.cc
            core/class_fitting.cc core/stereo_service.cc core/seed_class.cc core/warm_up.cc
            core/class_statistics.cc core/store_watcher.cc core/json_log.cc)
target_include_directories(silhouette_service_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_service_core PUBLIC silhouette_detect
  silhouette_stereo_recognise silhouette_model_store spdlog::spdlog)

add_library(silhouette_grpc_front STATIC grpc/grpc_services.cc grpc/status_mapping.cc
            grpc/request_log.cc grpc/call_gate.cc grpc/token_table.cc grpc/server_security.cc
            grpc/service_metrics.cc grpc/request_convert.cc grpc/readiness.cc)
target_include_directories(silhouette_grpc_front PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_grpc_front PUBLIC silhouette_service_core silhouette_proto_convert
  gRPC::grpc++ spdlog::spdlog prometheus-cpp::pull)

add_executable(silhouette-server main.cc allocator.cc)
target_link_libraries(silhouette-server PRIVATE silhouette_grpc_front gRPC::grpc++_reflection
  CLI11::CLI11)
# The class file a first start imports (seed_class.h): the source tree's shipped person
# model, or where an installation puts it (the container: /usr/local/share/silhouette).
set(SILHOUETTE_SEED_CLASS "${PROJECT_SOURCE_DIR}/models/person.class" CACHE FILEPATH
    "Class file silhouette-server imports into an empty store by default")
target_compile_definitions(silhouette-server PRIVATE
    SILHOUETTE_DEFAULT_SEED_CLASS="${SILHOUETTE_SEED_CLASS}")
# jemalloc (server/allocator.h says why); not under sanitizers, which replace malloc.
if(NOT SILHOUETTE_SANITIZE)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  target_link_libraries(silhouette-server PRIVATE PkgConfig::JEMALLOC)
  target_compile_definitions(silhouette-server PRIVATE SILHOUETTE_WITH_JEMALLOC)
endif()
