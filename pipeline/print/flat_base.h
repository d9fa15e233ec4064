// The flat base of the printable toy (issue #15): the solid cut by a horizontal plane just
// above its lowest point, so that the feet (or the underside) meet the plate in flat contacts.
//
// In: a closed textured toy in the printer frame (millimetres, z up) and the per-face part
// labels. Out: what lies above z = level, with the cut's rim textured by interpolating the
// crossing edges' texture coordinates, and the rim's closed loops. `cap_uv` >= 0 closes each
// loop with a flat cap textured at that uv row; -1 leaves the loops open (a plinth closes them).
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <string>
#include <vector>

namespace cs {

struct FlatBaseOptions {
  int cap_uv = -1;  // uv row the cap's corners use, or -1 for no cap
};

struct FlatBase {
  TexturedMesh toy;            // the part above the plane (+ caps); ill_textured kept per face
  std::vector<int> face_part;  // #F; -1 on cap faces
  double level = 0;            // the plane actually used (nudged off vertices by < 1e-5 mm)
  std::vector<std::vector<int>> rim_loops;  // vertex rows of `toy.mesh.V`, one list per loop
  std::vector<int> rim_uv;                  // uv rows on the rim (for its colour)
  double contact_area = 0;                  // area inside the rim loops (even-odd), mm^2
  std::vector<double> loop_areas;           // signed, per rim loop: > 0 round material
  std::string error;
  bool ok() const { return error.empty(); }
};

// The rim loops as polygons in the plate's plane (x, y), in the loops' order and orientation.
std::vector<std::vector<Eigen::Vector2d>> rim_polygons(const FlatBase& base);

// The rim loops' vertex rows one after the other: what indexes rim_polygons' points in order.
std::vector<int> rim_vertices(const FlatBase& base);

FlatBase cut_flat_base(const TexturedMesh& toy, const std::vector<int>& face_part, double level,
                       const FlatBaseOptions& options = {});

}  // namespace cs
