// Drawing frame to print millimetres, as shared/contracts/cli.md fixes it for creature.3mf:
// (x, y, z) = s * (X, -Z, Y) + t, with s making the height (drawing Y extent) the requested
// print height, and t putting the lowest point on z = 0 and centring x, y on the plate.
// A stand-in until the exporters branch provides the print transform; same formula.
#pragma once

#include <Eigen/Core>

#include "pipeline/core/mesh.h"

namespace cs {

struct PrintTransform {
  double scale = 1;  // s, millimetres per drawing pixel
  Eigen::Vector3d translation{0, 0, 0};
  Eigen::Vector3d apply(const Eigen::Vector3d& drawing) const {
    return scale * Eigen::Vector3d(drawing.x(), -drawing.z(), drawing.y()) + translation;
  }
};

// Fails (scale 0) on an empty or flat mesh.
PrintTransform print_transform_for(const TriMesh& drawing_mesh, double print_height_mm,
                                   const Eigen::Vector2d& plate_centre_mm);
// The mesh in print millimetres; the map is a rotation with scale, so faces stay outward CCW.
TriMesh to_print_frame(const TriMesh& drawing_mesh, const PrintTransform& transform);

}  // namespace cs
