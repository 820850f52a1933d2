# The model store: persistence of classes, examples and trained models in SQLite
# (outside the library, which knows nothing of SQLite; STYLE.md sec. 7).
find_package(SQLite3 REQUIRED)

add_library(silhouette_model_store STATIC
  blob_codec.cc
  model_rows.cc
  sqlite_statement.cc
  sqlite_store.cc
  validation.cc)
target_include_directories(silhouette_model_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(silhouette_model_store
  PUBLIC silhouette_classify
  PRIVATE SQLite::SQLite3)
