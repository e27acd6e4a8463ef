# Stage II (`inhaler`): carriers in the Aerolizer. Links the particle engine dpiflow_dem when it exists; until
# then it compiles the stage II pieces of stages/dem (geometry, flow fields, turbulent dispersion) itself.
file(GLOB DPIFLOW_INHALER_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dpiflow_stage_inhaler STATIC ${DPIFLOW_INHALER_SRC})
target_link_libraries(dpiflow_stage_inhaler PUBLIC dpiflow_core Eigen3::Eigen PRIVATE dpiflow_warnings)
if(TARGET dpiflow_dem)
  target_link_libraries(dpiflow_stage_inhaler PUBLIC dpiflow_dem)
else()
  set(dem ${CMAKE_SOURCE_DIR}/stages/dem)
  file(GLOB DPIFLOW_INHALER_DEM_SRC CONFIGURE_DEPENDS
       ${dem}/geometry/aerolizer*.cpp ${dem}/geometry/cylinder_wall.cpp ${dem}/geometry/disk_wall.cpp
       ${dem}/geometry/capsule_wall.cpp ${dem}/geometry/perforated_plate.cpp
       ${dem}/flow/swirl*.cpp ${dem}/flow/lattice*.cpp ${dem}/effects/turbulent_dispersion*.cpp)
  target_sources(dpiflow_stage_inhaler PRIVATE ${DPIFLOW_INHALER_DEM_SRC})
endif()
