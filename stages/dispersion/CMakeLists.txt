# dispersion: the join of stage II collision logs with the stage I response surfaces (paper Eq. 6).
# The surfaces are evaluated only through stages/surface/surface_eval.hpp, implemented by dpiflow_stage_surface.
# Without that library (not built yet) the stage still declares itself, but its run refuses with a clear message.
file(GLOB DPIFLOW_DISPERSION_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_dispersion STATIC ${DPIFLOW_DISPERSION_SRC})
target_link_libraries(dpiflow_stage_dispersion PUBLIC dpiflow_core PRIVATE dpiflow_warnings)
if(TARGET dpiflow_stage_surface)
  target_link_libraries(dpiflow_stage_dispersion PUBLIC dpiflow_stage_surface)
  target_compile_definitions(dpiflow_stage_dispersion PUBLIC DPIFLOW_DISPERSION_HAVE_SURFACE=1)
endif()
