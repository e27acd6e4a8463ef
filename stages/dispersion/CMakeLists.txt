# dispersion: the join of stage II collision logs with the stage I response surfaces (paper Eq. 6).
# The surfaces are evaluated only through stages/surface/surface_eval.hpp, implemented by dpiflow_stage_surface.
file(GLOB DPIFLOW_DISPERSION_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_dispersion STATIC ${DPIFLOW_DISPERSION_SRC})
target_link_libraries(dpiflow_stage_dispersion PUBLIC dpiflow_core dpiflow_stage_surface PRIVATE dpiflow_warnings)
