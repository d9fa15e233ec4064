// Paper 4.2.3: the symmetry plane from its drawn orientation (contract: annotations.md).
//
// In: d, the unit direction of P(n) in the drawing frame; a, the angle of the plane away from the
// drawing plane (radians); the pivot the rotation axis passes through (drawing frame, pixels).
// Out: the plane n . x + offset = 0 with n = (sin a d.x, sin a d.y, cos a), and the rotation that
// takes the drawing plane's normal +Z onto n about the axis through the pivot perpendicular to d.
#pragma once

#include "pipeline/core/plane.h"

namespace cs {

struct SymmetryOrientation {
  Eigen::Vector2d direction = Eigen::Vector2d(1, 0);  // drawing frame, unit
  double angle_rad = 0.0;
};

Plane symmetry_plane(const SymmetryOrientation& orientation, const Eigen::Vector3d& pivot);

// Rigid rotation (about the axis through pivot) mapping the plane z = pivot.z onto the plane.
Eigen::Isometry3d symmetry_rotation(const SymmetryOrientation& orientation,
                                    const Eigen::Vector3d& pivot);

// Image-coordinate direction (du, dv) to the unit drawing-frame direction (du, -dv).
Eigen::Vector2d drawing_direction(const Eigen::Vector2d& image_direction);

}  // namespace cs
