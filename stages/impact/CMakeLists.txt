# Stage I: the `coating` prerequisite, the `impact` stage and the generic `dem` scene stage.
file(GLOB DPIFLOW_STAGE_IMPACT_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_impact STATIC ${DPIFLOW_STAGE_IMPACT_SRC})
target_link_libraries(dpiflow_stage_impact PUBLIC dpiflow_core dpiflow_dem PRIVATE dpiflow_warnings)
