// Flat caps for the printable toy: the region of a plane bounded by closed loops, triangulated
// without new vertices, so that a cap shares its boundary edges with the surface it closes.
//
// In: closed polygons (2D, any orientation) that neither cross nor touch; a point inside an odd
// number of them is inside the region (the even-odd rule: a foot's cross-section is filled, a
// hole in it is not, a plinth's top is the oval less the feet standing on it).
// Out: triangles indexing the loops' points concatenated in order, counter-clockwise (+z).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cs {

struct PlanarTriangulation {
  Eigen::MatrixX3i F;  // #T x 3 into the concatenated loop points, counter-clockwise
  std::string error;   // empty on success: loops that cross or share points are refused
  bool ok() const { return error.empty(); }
};

PlanarTriangulation triangulate_nested_loops(
    const std::vector<std::vector<Eigen::Vector2d>>& loops);

}  // namespace cs
