// Generated mirror twins for the texture-transfer tests and benchmark: leg-like outlines
// (drawing frame, pixels), triangulated, mirrored and inflated into closed symmetric meshes.
#pragma once

#include "pipeline/assembly/twin_texture_transfer.h"

#include <Eigen/Geometry>

#include <functional>
#include <vector>

namespace cs::testing {

// A smooth leg: thigh at the top (junction side, y = 0), foot pointing +x at the bottom.
std::vector<Eigen::Vector2d> leg_outline(int chaikin_rounds = 4);

// A tube, slightly wider at the top: nearly the same both ways up.
std::vector<Eigen::Vector2d> tube_outline(int chaikin_rounds = 4);

// The near twin's texture coordinates: what it shows in the drawing, with the back half offset
// so that swapping halves would show: (X + 0.4 Z, Y + 0.2 Z).
Eigen::Vector2d drawing_coords_of(const Eigen::Vector3d& p);

// Closed mirror-symmetric mesh of an outline (plane z = 0), with drawing_coords_of() coordinates.
TwinSide make_twin(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& junction,
                   int target_triangles);

// A copy of `side` with every vertex moved by `warp` (3D, drawing frame), connectivity kept; its
// coordinates are left as the near twin's (wrong, as if covered) and its junction is warped.
TwinSide warped_copy(const TwinSide& side,
                     const std::function<Eigen::Vector3d(Eigen::Vector3d)>& warp);

// Similarity x -> s R x + t in XY, z -> s z.
struct Similarity {
  double angle = 0, scale = 1;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  Eigen::Vector3d inverse(const Eigen::Vector3d& p) const;
};

}  // namespace cs::testing
