# The model store: persistence of classes, examples and trained models in SQLite or
# PostgreSQL (outside the library, which knows nothing of either; ../shared/STYLE.md sec. 7).
find_package(SQLite3 REQUIRED)
# libpq only (Debian: libpq-dev); the server headers are not needed.
find_package(PostgreSQL REQUIRED)

# The interface, validation, blobs and class bundles here; the store both back ends
# share, with its rows and queries, in sql/; each back end in its folder with its
# session (connection, transactions, dialect) and its schema.
add_library(silhouette_model_store STATIC
  blob_codec.cc
  class_bundle.cc
  open_model_store.cc
  validation.cc
  sql/class_rows.cc
  sql/contour_rows.cc
  sql/model_rows.cc
  sql/sql_session.cc
  sql/sql_store.cc
  sql/sql_value.cc
  sql/stereo_rows.cc
  sqlite/sqlite_schema.cc
  sqlite/sqlite_session.cc
  sqlite/sqlite_statement.cc
  sqlite/sqlite_store.cc
  postgres/pg_connection.cc
  postgres/pg_schema.cc
  postgres/pg_session.cc
  postgres/postgres_store.cc)
target_include_directories(silhouette_model_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_model_store
  PUBLIC silhouette_classify
  PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL)
