#include "pipeline/modeling/symmetry_plane.h"

#include <cmath>

namespace cs {

Plane symmetry_plane(const SymmetryOrientation& o, const Eigen::Vector3d& pivot) {
  const Eigen::Vector2d d = o.direction.normalized();
  Plane plane;
  plane.normal = Eigen::Vector3d(std::sin(o.angle_rad) * d.x(), std::sin(o.angle_rad) * d.y(),
                                 std::cos(o.angle_rad));
  plane.offset = -plane.normal.dot(pivot);
  return plane;
}

Eigen::Isometry3d symmetry_rotation(const SymmetryOrientation& o, const Eigen::Vector3d& pivot) {
  const Eigen::Vector2d d = o.direction.normalized();
  const Eigen::Vector3d axis(-d.y(), d.x(), 0.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(pivot);
  T.rotate(Eigen::AngleAxisd(o.angle_rad, axis));
  T.translate(-pivot);
  return T;
}

Eigen::Vector2d drawing_direction(const Eigen::Vector2d& image_direction) {
  const Eigen::Vector2d d(image_direction.x(), -image_direction.y());
  const double n = d.norm();
  return n > 0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1, 0);
}

}  // namespace cs
