// Writes a painted print mesh as a 3MF that PrusaSlicer (2.4+) opens as a multi-material
// painted object: one object, millimetres, each triangle carrying its
// `slic3rpe:mmu_segmentation` code (mmu_painting.h). The file is written to a temporary path
// and renamed into place.
//
// In:  mesh in print millimetres (x, y on the plate, z up), one code per face. Extruder
//      colours and everything else about the printer come from the slicer profile.
// Out: an empty string on success, otherwise what went wrong.
#pragma once

#include <string>
#include <vector>

#include "pipeline/core/mesh.h"

namespace cs {

std::string write_mmu_3mf(const std::string& path, const TriMesh& mesh_mm,
                          const std::vector<std::string>& face_codes,
                          const std::string& object_name = "creature");

}  // namespace cs
