// Painting filaments onto the print mesh as PrusaSlicer's per-triangle multi-material
// segmentation (the 3MF attribute `slic3rpe:mmu_segmentation`). A face inside a region gets
// one state; a face on a border between filaments is split recursively into four (midpoint
// subdivision, as PrusaSlicer's TriangleSelector splits) where its texture samples disagree,
// each part taking one of the filaments of the face and its neighbours, down to
// `min_subtriangle_edge_mm`. The mesh itself is not changed.
//
// Encoding (PrusaSlicer 2.4+ TriangleSelector::serialize, then FacetsAnnotation's string):
// a node is one nibble -- a leaf is (state << 2) for states 0-2, or 0b1100 followed by a
// nibble (state - 3); a 4-way split is 0b0011 followed by its children 3, 2, 1, 0. The
// nibbles are written as upper-case hex digits in reverse order (the first nibble is the
// last character). Children of a triangle (v0, v1, v2) with midpoints m01, m12, m20 are
// 0: (v0, m01, m20), 1: (m01, v1, m12), 2: (m12, v2, m20), 3: (m01, m12, m20).
// State k + 1 is extruder k + 1, i.e. filament index k; state 0 is the object's extruder.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/print/filament_quantisation.h"

namespace cs {

struct MmuPaintingOptions {
  double mm_per_unit = 1.0;
  int max_depth = 4;                     // splits per face at most
  double min_subtriangle_edge_mm = 0.4;  // no finer than about a nozzle width
};

struct MmuPainting {
  std::vector<std::string> face_code;  // #F, the attribute value of each face
  int split_faces = 0;                 // border faces that were subdivided
  int leaves = 0;                      // painted triangles in all
};

MmuPainting paint_filaments(const TexturedMesh& mesh, const std::vector<Filament>& filaments,
                            const FilamentQuantisation& quantisation,
                            const MmuPaintingOptions& options = {});

// One painted part of a face: barycentric corners (rows: corner, cols: b0 b1 b2) and state.
struct PaintedPart {
  Eigen::Matrix3d barycentric;
  int state = 0;
};
// Decodes an attribute value the way PrusaSlicer reads it; false on a malformed string.
bool decode_mmu_segmentation(const std::string& code, std::vector<PaintedPart>* parts);
// The attribute value of a face painted with one state.
std::string mmu_leaf_code(int state);

}  // namespace cs
