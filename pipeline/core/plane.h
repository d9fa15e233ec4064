// A plane n . x + offset = 0 with unit normal n, in the drawing frame (pixels).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cs {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  double signed_distance(const Eigen::Vector3d& x) const { return normal.dot(x) + offset; }
  Eigen::Vector3d reflect(const Eigen::Vector3d& x) const {
    return x - 2.0 * signed_distance(x) * normal;
  }
  // Linear part R and translation t of the reflection x -> R x + t.
  Eigen::Matrix3d reflection_matrix() const {
    return Eigen::Matrix3d::Identity() - 2.0 * normal * normal.transpose();
  }
  Eigen::Vector3d reflection_offset() const { return -2.0 * offset * normal; }
  Eigen::Vector3d point_on_plane() const { return -offset * normal; }
};

}  // namespace cs
