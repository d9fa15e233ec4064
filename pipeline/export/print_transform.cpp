#include "pipeline/export/print_transform.h"

#include <cmath>

namespace cs {

Eigen::Matrix3d drawing_to_print_rotation() {
  Eigen::Matrix3d r;
  r << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return r;
}

Eigen::Vector3d PrintTransform::apply(const Eigen::Vector3d& drawing_point) const {
  return scale * (drawing_to_print_rotation() * drawing_point) + translation;
}

Eigen::MatrixX3d PrintTransform::apply(const Eigen::MatrixX3d& drawing_points) const {
  Eigen::MatrixX3d out = (scale * drawing_points * drawing_to_print_rotation().transpose());
  out.rowwise() += translation.transpose();
  return out;
}

Eigen::Matrix4d PrintTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * drawing_to_print_rotation();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

PrintTransform print_transform(const Eigen::MatrixX3d& V, const PrintTransformOptions& options) {
  PrintTransform result;
  if (V.rows() == 0) {
    result.error = "print transform: the mesh has no vertices";
    return result;
  }
  if (!V.allFinite()) {
    result.error = "print transform: the mesh has non-finite vertex coordinates";
    return result;
  }
  if (!std::isfinite(options.print_height_mm) || options.print_height_mm <= 0.0) {
    result.error = "print transform: the print height must be a positive number of millimetres";
    return result;
  }
  if (!options.plate_centre_mm.allFinite()) {
    result.error = "print transform: the plate centre must be finite";
    return result;
  }
  const Eigen::RowVector3d lo = V.colwise().minCoeff();
  const Eigen::RowVector3d hi = V.colwise().maxCoeff();
  const double height_px = hi.y() - lo.y();
  if (!(height_px > 0.0)) {
    result.error = "print transform: the mesh has no height (all vertices share one Y)";
    return result;
  }
  result.scale = options.print_height_mm / height_px;
  const double s = result.scale;
  // Printer x = s X + t_x, y = -s Z + t_y, z = s Y + t_z.
  result.translation.x() = options.plate_centre_mm.x() - s * 0.5 * (lo.x() + hi.x());
  result.translation.y() = options.plate_centre_mm.y() + s * 0.5 * (lo.z() + hi.z());
  result.translation.z() = -s * lo.y();
  return result;
}

TriMesh to_print_frame(const TriMesh& drawing_mesh, const PrintTransform& transform) {
  return TriMesh{transform.apply(drawing_mesh.V), drawing_mesh.F};
}

}  // namespace cs
