# Debian's python3 (no third-party modules) for the Python tests and checks below.
find_program(SILHOUETTE_PYTHON3 NAMES python3 HINTS /usr/bin REQUIRED)
silhouette_test(server_e2e_test
  SOURCES server_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/built_binary.cc
  DEPS silhouette_proto_convert silhouette_synth silhouette_scan opencv_imgcodecs)
target_include_directories(server_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
# The tests start these binaries.
add_dependencies(server_e2e_test silhouette-server silhouette)

silhouette_test(stereo_e2e_test
  SOURCES stereo_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/stereo_fixtures.cc
          ../testing/built_binary.cc
  DEPS silhouette_proto_convert opencv_imgproc opencv_imgcodecs)
target_include_directories(stereo_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(stereo_e2e_test silhouette-server silhouette)

silhouette_test(security_e2e_test
  SOURCES security_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/built_binary.cc
  DEPS silhouette_proto_convert)
target_include_directories(security_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(security_e2e_test silhouette-server silhouette)

silhouette_test(observability_e2e_test
  SOURCES observability_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/built_binary.cc
  DEPS silhouette_proto_convert)
target_include_directories(observability_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(observability_e2e_test PRIVATE
    SILHOUETTE_PYTHON3="${SILHOUETTE_PYTHON3}")
add_dependencies(observability_e2e_test silhouette-server silhouette)

silhouette_test(backup_e2e_test
  SOURCES backup_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/built_binary.cc
  DEPS silhouette_proto_convert)
target_include_directories(backup_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(backup_e2e_test silhouette-server silhouette silhouette-sim)

find_package(SQLite3 REQUIRED)
find_package(PostgreSQL REQUIRED)
# On a SQLite file and on throw-away PostgreSQL servers (tests/testing/postgres_server.h),
# read back through the store's own API, a SQLite file checked and a PostgreSQL database
# held and watched through plain connections.
silhouette_test(fault_tolerance_e2e_test
  SOURCES fault_tolerance_e2e_test.cc server_process.cc ../testing/child_process.cc
          ../testing/built_binary.cc ../testing/postgres_server.cc
          ../model_store/postgres_test_support.cc
  DEPS silhouette_proto_convert silhouette_synth silhouette_model_store SQLite::SQLite3
       PostgreSQL::PostgreSQL)
target_include_directories(fault_tolerance_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(fault_tolerance_e2e_test silhouette-server silhouette)

# Three servers on one throw-away PostgreSQL server (tests/testing/postgres_server.h).
silhouette_test(replicas_e2e_test
  SOURCES replicas_e2e_test.cc server_process.cc ../testing/child_process.cc ../testing/postgres_server.cc
  DEPS silhouette_proto_convert silhouette_synth PostgreSQL::PostgreSQL)
target_include_directories(replicas_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(replicas_e2e_test silhouette-server)

# bench/heldout_range.py on a tiny subset of the heldout_dev range scans (skipped, exit
# 77, when the shared data is missing). Debian's python3, no third-party modules.
if(SILHOUETTE_PYTHON3)
  add_test(NAME heldout_range_smoke_test
           COMMAND ${SILHOUETTE_PYTHON3} -B ${CMAKE_CURRENT_SOURCE_DIR}/heldout_range_smoke_test.py
                   --build-dir ${CMAKE_BINARY_DIR}
                   --data ${SILHOUETTE_SHARED_DATA}/heldout_dev/range)
  set_tests_properties(heldout_range_smoke_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  # bench/real_range.py on the SemanticKITTI sweep of the shared data (skipped, exit 77,
  # when the shared data folder is missing).
  add_test(NAME real_range_smoke_test
           COMMAND ${SILHOUETTE_PYTHON3} -B ${CMAKE_CURRENT_SOURCE_DIR}/real_range_smoke_test.py
                   --build-dir ${CMAKE_BINARY_DIR}
                   --data ${SILHOUETTE_SHARED_DATA})
  set_tests_properties(real_range_smoke_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  # bench/generated_range.py on two of the range evaluation's generated scans (skipped,
  # exit 77, when the shared meshes are missing).
  add_test(NAME generated_range_smoke_test
           COMMAND ${SILHOUETTE_PYTHON3} -B ${CMAKE_CURRENT_SOURCE_DIR}/generated_range_smoke_test.py
                   --build-dir ${CMAKE_BINARY_DIR}
                   --data ${SILHOUETTE_SHARED_DATA})
  set_tests_properties(generated_range_smoke_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  # bench/heldout_stereo.py on the heldout_dev stereo pairs (skipped, exit 77, when they
  # are missing).
  add_test(NAME heldout_stereo_smoke_test
           COMMAND ${SILHOUETTE_PYTHON3} -B ${CMAKE_CURRENT_SOURCE_DIR}/heldout_stereo_smoke_test.py
                   --build-dir ${CMAKE_BINARY_DIR}
                   --data ${SILHOUETTE_SHARED_DATA})
  set_tests_properties(heldout_stereo_smoke_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  # The Grafana dashboard's checker refuses broken dashboards (observability_e2e_test
  # runs it on the shipped dashboard against a real scrape).
  add_test(NAME grafana_dashboard_check_test
           COMMAND ${SILHOUETTE_PYTHON3} -B ${PROJECT_SOURCE_DIR}/deploy/grafana/check_dashboard_test.py)
endif()

# The Python client (client/python) against the real server: installed into a fresh
# virtualenv with pip (no package index), then its pytest suite.
add_test(NAME python_client_test
         COMMAND ${PROJECT_SOURCE_DIR}/client/python/tests/run.sh
                 ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/python_client)
set_tests_properties(python_client_test PROPERTIES TIMEOUT 900)
