# command: any external program as a task (input document on stdin, one JSON object on stdout).
add_library(dpiflow_stage_command STATIC command_stage.cpp program.cpp)
target_link_libraries(dpiflow_stage_command PUBLIC dpiflow_core PRIVATE dpiflow_warnings)
