// Render the Aerolizer's wall surfaces as a legacy VTK POLYDATA file (ASCII) that ParaView opens: quads and
// triangles with a CELL_DATA scalar `region` (AerolizerRegion index). The capsule is drawn at time t.
#pragma once
#include <string>

#include "stages/dem/geometry/aerolizer.hpp"

namespace dpiflow::dem {

struct VtkMeshStats {
  long points = 0;
  long polygons = 0;
};

// Writes `path`; throws std::runtime_error if the file cannot be written. `segments` = facets per full
// circle.
VtkMeshStats write_aerolizer_vtk(const Aerolizer& device, const std::string& path, double t = 0.0,
                                 int segments = 64);

}  // namespace dpiflow::dem
