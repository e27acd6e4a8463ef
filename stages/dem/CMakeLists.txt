# The particle engine shared by the DEM stages (stage I impact, stage II inhaler). Globbed recursively: files
# added under geometry/, flow/, effects/ or analysis/ join the library without editing this file.
file(GLOB_RECURSE DPIFLOW_DEM_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_dem STATIC ${DPIFLOW_DEM_SRC})
target_link_libraries(dpiflow_dem PUBLIC dpiflow_core Eigen3::Eigen PRIVATE dpiflow_warnings)
