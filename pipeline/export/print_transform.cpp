#include "pipeline/export/print_transform.h"

#include <Eigen/Geometry>

#include <cmath>

namespace cs {

Eigen::Matrix3d drawing_to_print_rotation() {
  Eigen::Matrix3d r;
  r << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return r;
}

Eigen::Matrix3d print_rotation(const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = up.normalized();
  Eigen::Vector3d toward_viewer = Eigen::Vector3d::UnitZ() - z.z() * z;
  if (toward_viewer.norm() < 1e-6) return drawing_to_print_rotation();
  const Eigen::Vector3d y = -toward_viewer.normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return r;
}

Eigen::MatrixX3d print_to_view_frame(const Eigen::MatrixX3d& print_points) {
  return print_points * drawing_to_print_rotation();  // R^-1 = R^T, applied to row vectors
}

Eigen::Vector3d PrintTransform::apply(const Eigen::Vector3d& drawing_point) const {
  return scale * (rotation * drawing_point) + translation;
}

Eigen::MatrixX3d PrintTransform::apply(const Eigen::MatrixX3d& drawing_points) const {
  Eigen::MatrixX3d out = (scale * drawing_points * rotation.transpose());
  out.rowwise() += translation.transpose();
  return out;
}

Eigen::Matrix4d PrintTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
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
  if (!options.up.allFinite() || options.up.norm() == 0.0) {
    result.error = "print transform: the up direction must be a finite, non-zero vector";
    return result;
  }
  result.rotation = print_rotation(options.up);
  const Eigen::MatrixX3d R = V * result.rotation.transpose();
  const Eigen::RowVector3d lo = R.colwise().minCoeff();
  const Eigen::RowVector3d hi = R.colwise().maxCoeff();
  const double height = hi.z() - lo.z();
  if (!(height > 0.0)) {
    result.error = "print transform: the mesh has no height (all vertices share one Y)";
    return result;
  }
  result.scale = options.print_height_mm / height;
  const double s = result.scale;
  result.translation.x() = options.plate_centre_mm.x() - s * 0.5 * (lo.x() + hi.x());
  result.translation.y() = options.plate_centre_mm.y() - s * 0.5 * (lo.y() + hi.y());
  result.translation.z() = -s * lo.z();
  return result;
}

TriMesh to_print_frame(const TriMesh& drawing_mesh, const PrintTransform& transform) {
  return TriMesh{transform.apply(drawing_mesh.V), drawing_mesh.F};
}

}  // namespace cs
