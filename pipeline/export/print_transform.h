// The map from the drawing frame (pixels, Y up, Z toward the viewer) to the printer's frame
// (millimetres, z up from the plate): (x, y, z) = s * R * (X, Y, Z) + t, where R turns the
// creature's up (report.json print.up, shared/contracts/cli.md) onto z and keeps the drawing's
// view facing -y. For the drawing's own up (0, 1, 0), R (X, Y, Z) = (X, -Z, Y).
// A proper rotation (det +1) and a uniform scale, so outward CCW faces stay outward CCW.
#pragma once

#include "pipeline/core/mesh.h"

#include <Eigen/Core>

#include <string>

namespace cs {

struct PrintTransformOptions {
  double print_height_mm = 80.0;  // the solid's extent along z after the transform
  // Where the centre of the solid's x-y bounding box lands. The default is the middle of a
  // 250 x 210 mm plate (Prusa i3 MK3S, PrusaSlicer's reference bed); slicers that re-centre
  // on import are unaffected by it.
  Eigen::Vector2d plate_centre_mm{125.0, 105.0};
  Eigen::Vector3d up{0.0, 1.0, 0.0};  // the creature's up in the drawing frame (any length > 0)
};

struct PrintTransform {
  double scale = 1.0;                                      // s, millimetres per drawing pixel
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // t, millimetres
  std::string error;                                       // empty on success

  bool ok() const { return error.empty(); }
  // Drawing-frame point (pixels) -> printer point (mm).
  Eigen::Vector3d apply(const Eigen::Vector3d& drawing_point) const;
  // #V x 3 drawing-frame positions -> #V x 3 printer positions.
  Eigen::MatrixX3d apply(const Eigen::MatrixX3d& drawing_points) const;
  // The same map as a 4 x 4 homogeneous matrix acting on column vectors.
  Eigen::Matrix4d matrix() const;
};

// The rotation part (X, Y, Z) -> (X, -Z, Y) as a matrix acting on column vectors.
Eigen::Matrix3d drawing_to_print_rotation();

// R for the creature's up `up` (drawing frame): rows are the printer's x, y and z axes. z = up;
// y = -(the viewer's Z less its part along up); x = y cross z. Falls back to turning the
// drawing's up onto z when `up` is along the view direction.
Eigen::Matrix3d print_rotation(const Eigen::Vector3d& up);

// Printer-frame positions (#V x 3, mm) turned into the drawing's view frame (X right, Y up, Z
// toward the viewer): (X, Y, Z) = (x, z, -y), the inverse of drawing_to_print_rotation. The toy
// stands upright with the plate's front toward the viewer; units stay millimetres. The frame
// that the preview, the kiosk's screen and the filament preview show the printable toy in.
Eigen::MatrixX3d print_to_view_frame(const Eigen::MatrixX3d& print_points);

// R, s and t for the vertices V (#V x 3, drawing frame, pixels): s makes the extent along z equal
// options.print_height_mm, t puts the lowest point on z = 0 and the x-y bounding-box centre on
// options.plate_centre_mm. Fails (error set) for no vertices, non-finite coordinates, a
// non-positive or non-finite height, a zero or non-finite up, or a solid with no extent along up.
PrintTransform print_transform(const Eigen::MatrixX3d& V, const PrintTransformOptions& options);

// The mesh in printer millimetres; the map is a rotation with scale, so faces stay outward CCW.
TriMesh to_print_frame(const TriMesh& drawing_mesh, const PrintTransform& transform);

}  // namespace cs
