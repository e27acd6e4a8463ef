# Stage II (`inhaler`): carriers in the Aerolizer, on the particle engine's geometry and flow fields.
file(GLOB DPIFLOW_INHALER_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_inhaler STATIC ${DPIFLOW_INHALER_SRC})
target_link_libraries(dpiflow_stage_inhaler PUBLIC dpiflow_core dpiflow_dem Eigen3::Eigen PRIVATE dpiflow_warnings)
