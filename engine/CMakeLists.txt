# engine/core: the types every component shares (json, stage declarations, registry, units, diagnostics).
file(GLOB DPIFLOW_CORE_SRC CONFIGURE_DEPENDS core/*.cpp)
add_library(dpiflow_core STATIC ${DPIFLOW_CORE_SRC})
target_link_libraries(dpiflow_core PUBLIC nlohmann_json::nlohmann_json PRIVATE dpiflow_warnings)
target_compile_definitions(dpiflow_core PRIVATE DPIFLOW_VERSION_STRING="${DPIFLOW_VERSION_STRING}")

# engine: workflow parsing and expansion, scheduler, executors, progress. Knows no physics.
file(GLOB_RECURSE DPIFLOW_ENGINE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER DPIFLOW_ENGINE_SRC EXCLUDE REGEX "/engine/(core|cli)/")
add_library(dpiflow_engine STATIC ${DPIFLOW_ENGINE_SRC})
target_link_libraries(dpiflow_engine PUBLIC dpiflow_core dpiflow_store yaml-cpp spdlog::spdlog Threads::Threads
                      PRIVATE dpiflow_warnings)
