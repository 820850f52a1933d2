# The model store: persistence of classes, examples and trained models in SQLite or
# PostgreSQL (outside the library, which knows nothing of either; STYLE.md sec. 7).
find_package(SQLite3 REQUIRED)
# libpq only (Debian: libpq-dev); the server headers are not needed.
find_package(PostgreSQL REQUIRED)

add_library(silhouette_model_store STATIC
  blob_codec.cc
  class_bundle.cc
  model_rows.cc
  open_model_store.cc
  pg_class_rows.cc
  pg_connection.cc
  pg_contour_rows.cc
  pg_model_rows.cc
  pg_schema.cc
  pg_stereo_rows.cc
  postgres_store.cc
  sqlite_statement.cc
  sqlite_store.cc
  validation.cc)
target_include_directories(silhouette_model_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_model_store
  PUBLIC silhouette_classify
  PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL)
