#include "stages/registry.hpp"

// register_all_stages(): one call per folder of DPIFLOW_STAGE_FOLDERS (stages/CMakeLists.txt).
#include "stage_list.inc"
