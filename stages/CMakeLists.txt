# One folder per stage, each a library dpiflow_stage_<folder> with a register.hpp declaring
#   void register_<folder>_stages(dpiflow::StageRegistry&);
# stages/dem is the particle engine shared by the DEM stages (library dpiflow_dem), not a stage itself.
# Stages link dpiflow_core only: they know nothing of SQLite or the scheduler.
set(DPIFLOW_STAGE_FOLDERS command noop impact surface inhaler dispersion)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()

add_library(dpiflow_stages STATIC registry.cpp)
target_link_libraries(dpiflow_stages PUBLIC dpiflow_core PRIVATE dpiflow_warnings)
foreach(folder IN LISTS DPIFLOW_STAGE_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
    string(TOUPPER ${folder} upper)
    target_compile_definitions(dpiflow_stages PRIVATE DPIFLOW_HAVE_STAGE_${upper}=1)
    target_link_libraries(dpiflow_stages PUBLIC dpiflow_stage_${folder})
  endif()
endforeach()
