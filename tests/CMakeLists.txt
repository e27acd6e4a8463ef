# One GoogleTest executable per folder (tests/<component>/*.cpp), labelled with the folder name and `fast`.
# Files named slow_*.cpp go into test_<component>_slow, labelled `slow`: whole-run physics and fault-injection
# tests that are too slow for the sanitizer pass (.ci/test runs `-L fast` under ASan/UBSan).
# The sanitizer pass runs the fast tests only: it need not build the slow ones (DPIFLOW_BUILD_SLOW_TESTS=OFF).
option(DPIFLOW_BUILD_SLOW_TESTS "build the slow tests (whole runs, fault injection, Slurm)" ON)
set(DPIFLOW_TEST_FOLDERS core engine store run cli dem impact surface inhaler dispersion report)
function(dpiflow_add_test_exe name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dpiflow_engine dpiflow_store dpiflow_stages
                        GTest::gtest GTest::gtest_main dpiflow_warnings)
  target_compile_definitions(${name} PRIVATE
    DPIFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DPIFLOW_BIN="$<TARGET_FILE:dpiflow>")
  add_dependencies(${name} dpiflow)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS "${label}")
endfunction()
foreach(folder IN LISTS DPIFLOW_TEST_FOLDERS)
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  set(fast ${all})
  list(FILTER fast EXCLUDE REGEX "/slow_[^/]*\\.cpp$")
  set(slow ${all})
  list(FILTER slow INCLUDE REGEX "/slow_[^/]*\\.cpp$")
  if(fast)
    dpiflow_add_test_exe(test_${folder} "fast;${folder}" ${fast})
  endif()
  if(slow AND DPIFLOW_BUILD_SLOW_TESTS)
    dpiflow_add_test_exe(test_${folder}_slow "slow;${folder}" ${slow})
  endif()
endforeach()
