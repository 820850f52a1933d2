# tests for model_store
# The tests open store files with a plain SQLite connection too, to inspect and damage them.
find_package(SQLite3 REQUIRED)
silhouette_test(model_store_test
  SOURCES sqlite_store_test.cc blob_codec_test.cc validation_test.cc
  DEPS silhouette_model_store SQLite::SQLite3)
