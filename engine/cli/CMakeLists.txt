# The command-line tool: wires the engine, the store and the stages. One file per command (cmd_*.cpp), each
# registering itself in the command table (commands.hpp).
file(GLOB DPIFLOW_CLI_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dpiflow ${DPIFLOW_CLI_SRC})
target_link_libraries(dpiflow PRIVATE dpiflow_engine dpiflow_store dpiflow_stages CLI11::CLI11 dpiflow_warnings)
