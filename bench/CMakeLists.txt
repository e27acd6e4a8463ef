# Benchmarks: built with the project, never run by ctest. Each has its command in bench/README-*.md.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER bench_srcs EXCLUDE REGEX "/dem_effects_cost\\.cpp$")
find_package(benchmark QUIET)
foreach(src IN LISTS bench_srcs)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dpiflow_engine dpiflow_store dpiflow_stages dpiflow_warnings)
  if(benchmark_FOUND)
    target_link_libraries(${name} PRIVATE benchmark::benchmark)
  endif()
endforeach()

# Effects on demand (bench/dem_effects_cost.sh): the same contact-only scene against the normal particle
# engine and against a copy of it compiled with -DDPIFLOW_DEM_ONLY_CONTACT, where the force loops of the
# other effects do not exist. Both link only the particle engine and dpiflow_core, so they differ in nothing
# else.
if(TARGET dpiflow_dem)
  file(GLOB_RECURSE dem_only_contact_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/stages/dem/*.cpp)
  add_library(dpiflow_dem_only_contact STATIC EXCLUDE_FROM_ALL ${dem_only_contact_srcs})
  target_compile_definitions(dpiflow_dem_only_contact PUBLIC DPIFLOW_DEM_ONLY_CONTACT)
  target_link_libraries(dpiflow_dem_only_contact PUBLIC dpiflow_core Eigen3::Eigen PRIVATE dpiflow_warnings)
  add_executable(dem_effects_cost dem_effects_cost.cpp)
  target_link_libraries(dem_effects_cost PRIVATE dpiflow_dem dpiflow_core dpiflow_warnings)
  add_executable(dem_effects_cost_only_contact EXCLUDE_FROM_ALL dem_effects_cost.cpp)
  target_link_libraries(dem_effects_cost_only_contact PRIVATE dpiflow_dem_only_contact dpiflow_core
                        dpiflow_warnings)
endif()
