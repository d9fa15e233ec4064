#include "pipeline/print/print_transform.h"

namespace cs {

PrintTransform print_transform_for(const TriMesh& drawing_mesh, double print_height_mm,
                                   const Eigen::Vector2d& plate_centre_mm) {
  PrintTransform t;
  t.scale = 0;
  if (drawing_mesh.V.rows() == 0 || !(print_height_mm > 0)) return t;
  const Eigen::Vector3d lo = drawing_mesh.V.colwise().minCoeff();
  const Eigen::Vector3d hi = drawing_mesh.V.colwise().maxCoeff();
  const double height = hi.y() - lo.y();
  if (!(height > 0)) return t;
  t.scale = print_height_mm / height;
  // Rotated and scaled box: x from X, y from -Z, z from Y.
  const Eigen::Vector3d rlo(t.scale * lo.x(), -t.scale * hi.z(), t.scale * lo.y());
  const Eigen::Vector3d rhi(t.scale * hi.x(), -t.scale * lo.z(), t.scale * hi.y());
  t.translation = Eigen::Vector3d(plate_centre_mm.x() - (rlo.x() + rhi.x()) / 2,
                                  plate_centre_mm.y() - (rlo.y() + rhi.y()) / 2, -rlo.z());
  return t;
}

TriMesh to_print_frame(const TriMesh& drawing_mesh, const PrintTransform& transform) {
  TriMesh out;
  out.F = drawing_mesh.F;
  out.V.resize(drawing_mesh.V.rows(), 3);
  for (int v = 0; v < drawing_mesh.V.rows(); ++v)
    out.V.row(v) = transform.apply(drawing_mesh.V.row(v).transpose()).transpose();
  return out;
}

}  // namespace cs
