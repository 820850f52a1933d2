# The model store: persistence of classes, examples and trained models in SQLite or
# PostgreSQL (outside the library, which knows nothing of either; ../shared/STYLE.md sec. 7).
find_package(SQLite3 REQUIRED)
# libpq only (Debian: libpq-dev); the server headers are not needed.
find_package(PostgreSQL REQUIRED)

# The interface, validation, blobs, class bundles and the row mapping both back ends
# share here; each back end in its folder with its schema and queries.
add_library(silhouette_model_store STATIC
  blob_codec.cc
  class_bundle.cc
  model_rows.cc
  open_model_store.cc
  validation.cc
  sqlite/sqlite_statement.cc
  sqlite/sqlite_store.cc
  postgres/pg_class_rows.cc
  postgres/pg_connection.cc
  postgres/pg_contour_rows.cc
  postgres/pg_model_rows.cc
  postgres/pg_schema.cc
  postgres/pg_stereo_rows.cc
  postgres/postgres_store.cc)
target_include_directories(silhouette_model_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_model_store
  PUBLIC silhouette_classify
  PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL)
