# silhouette-client, the Python package: the wheel lands in <build>/python/. Debian's
# python3 (its grpcio, protobuf, numpy), never a pyenv or virtualenv found first on PATH.
# Without python3 (the server's container build stage) there is no wheel to build.
find_program(SILHOUETTE_PYTHON3 NAMES python3 HINTS /usr/bin)
if(NOT SILHOUETTE_PYTHON3)
  message(STATUS "python3 not found: the silhouette-client wheel is not built")
  return()
endif()
file(GLOB_RECURSE SILHOUETTE_PY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/silhouette_client/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/build_backend/*.py)
set(SILHOUETTE_WHEEL ${CMAKE_BINARY_DIR}/python/silhouette_client-0.1.0-py3-none-any.whl)
add_custom_command(
  OUTPUT ${SILHOUETTE_WHEEL}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python
  COMMAND ${SILHOUETTE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/build_backend/silhouette_build.py
          ${CMAKE_BINARY_DIR}/python
  DEPENDS ${SILHOUETTE_PY_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml
          ${PROJECT_SOURCE_DIR}/proto/silhouette/v1/silhouette.proto
          ${PROJECT_SOURCE_DIR}/proto/grpc/health/v1/health.proto
  COMMENT "silhouette-client wheel")
add_custom_target(python_wheel ALL DEPENDS ${SILHOUETTE_WHEEL})
