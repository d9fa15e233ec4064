// Paper 4.1: the two-sided, mirror-symmetric mesh structure of a part.
//
// In: a planar triangulation of the outline region (drawing frame, pixels).
// Out: the closed connectivity made by mirroring the triangulation across the symmetry plane and
// joining both copies along the outline. Vertex layout:
//   [0, num_seam)                          the symmetry curve M (the outline loop, in order)
//   [num_seam, num_seam + num_side)         one side ("front", +Z at angle 0)
//   [num_seam + num_side, num_seam + 2*num_side)  their mirror images ("back")
// mirror[i] is the symmetric partner of vertex i (itself on M); the pairs form the set S.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/modeling/triangulate_outline.h"

#include <vector>

namespace cs {

struct SymmetricPartMesh {
  Eigen::MatrixX3i F;  // front faces first, then back faces; outward orientation
  int num_seam = 0;
  int num_side = 0;
  std::vector<int> mirror;  // #V
  Eigen::MatrixX2d domain;  // planar positions of seam + front vertices (num_seam + num_side)
  std::vector<std::vector<int>> neighbors;  // #V sorted vertex adjacency lists

  int num_vertices() const { return num_seam + 2 * num_side; }
  bool is_seam(int v) const { return v < num_seam; }
  bool is_front(int v) const { return v >= num_seam && v < num_seam + num_side; }
  bool is_back(int v) const { return v >= num_seam + num_side; }
};

SymmetricPartMesh make_symmetric_mesh(const OutlineTriangulation& triangulation);

}  // namespace cs
