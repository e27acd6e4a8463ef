# The `surface` stage: response surfaces fitted to the impact results (Ceres + a direct QR solve), and the
# evaluation contract (surface_eval.hpp) the dispersion stage uses. Also the fitter behind `dpiflow fit`.
file(GLOB DPIFLOW_SURFACE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_surface STATIC ${DPIFLOW_SURFACE_SRC})
target_link_libraries(dpiflow_stage_surface PUBLIC dpiflow_core Eigen3::Eigen PRIVATE Ceres::ceres dpiflow_warnings)
