# noop: a trivial stage for tests and benchmarks (and the inline executor's throughput target).
add_library(dpiflow_stage_noop STATIC noop_stage.cpp)
target_link_libraries(dpiflow_stage_noop PUBLIC dpiflow_core PRIVATE dpiflow_warnings)
