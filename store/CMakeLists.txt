# store: SQLite schema + migrations, task cache, typed result tables and views, read-only queries.
file(GLOB_RECURSE DPIFLOW_STORE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_store STATIC ${DPIFLOW_STORE_SRC})
target_link_libraries(dpiflow_store PUBLIC dpiflow_core SQLite::SQLite3 spdlog::spdlog PRIVATE dpiflow_warnings)
