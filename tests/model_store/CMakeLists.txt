# tests for model_store
# The tests open store files with a plain SQLite connection too, to inspect and damage them.
find_package(SQLite3 REQUIRED)
silhouette_test(model_store_test
  SOURCES sqlite_store_test.cc blob_codec_test.cc validation_test.cc location_for_logs_test.cc
          store_test_data.cc
  DEPS silhouette_model_store SQLite::SQLite3)

# PostgresStore against a real, throw-away PostgreSQL server (tests/testing/postgres_server.h;
# the Debian package postgresql, which scripts/install-deps.sh --test installs). Tests
# look at and damage the database through a plain libpq connection.
find_package(PostgreSQL REQUIRED)
silhouette_test(postgres_store_test
  SOURCES postgres_store_test.cc postgres_replicas_test.cc postgres_test_support.cc
          store_test_data.cc ../testing/postgres_server.cc ../testing/child_process.cc
  DEPS silhouette_model_store PostgreSQL::PostgreSQL)

# The ModelStore contract, one suite over SQLite (memory, file) and PostgreSQL.
silhouette_test(store_contract_test
  SOURCES store_contract_test.cc postgres_test_support.cc store_test_data.cc
          ../testing/postgres_server.cc ../testing/child_process.cc
  DEPS silhouette_model_store SQLite::SQLite3 PostgreSQL::PostgreSQL)
