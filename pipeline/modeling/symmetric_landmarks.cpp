#include "pipeline/modeling/symmetric_landmarks.h"

#include <Eigen/Dense>

#include <limits>

namespace cs {

SymmetricLandmarkSolution solve_symmetric_landmarks_for_pair(
    const TriMesh& mesh, const Plane& plane, int vertex_first, int vertex_second,
    const Eigen::Vector2d& first, const Eigen::Vector2d& second,
    const SymmetricLandmarkOptions& options) {
  // Unknown x = position of the first vertex; the second is R x + t.
  const Eigen::Matrix3d R = plane.reflection_matrix();
  const Eigen::Vector3d t = plane.reflection_offset();
  const Eigen::Vector3d x0 = mesh.V.row(vertex_first).transpose();
  Eigen::Matrix<double, 7, 3> M = Eigen::Matrix<double, 7, 3>::Zero();
  Eigen::Matrix<double, 7, 1> r;
  M.block<2, 3>(0, 0) = Eigen::Matrix<double, 2, 3>::Identity();
  r.head<2>() = first;
  M.block<2, 3>(2, 0) = R.topRows<2>();
  r.segment<2>(2) = second - t.head<2>();
  const double w = std::sqrt(options.depth_regularization);
  M.block<3, 3>(4, 0) = w * Eigen::Matrix3d::Identity();
  r.tail<3>() = w * x0;
  const Eigen::Vector3d x = (M.transpose() * M).ldlt().solve(M.transpose() * r);
  SymmetricLandmarkSolution s;
  s.vertex_first = vertex_first;
  s.vertex_second = vertex_second;
  s.position_first = x;
  s.position_second = R * x + t;
  return s;
}

SymmetricLandmarkSolution solve_symmetric_landmarks(const TriMesh& mesh,
                                                    const std::vector<int>& mirror,
                                                    const Plane& plane,
                                                    const Eigen::Vector2d& first,
                                                    const Eigen::Vector2d& second,
                                                    const SymmetricLandmarkOptions& options) {
  Eigen::MatrixX3d normals;
  Eigen::VectorXd areas;
  vertex_normals_and_areas(mesh.V, mesh.F, normals, areas);
  // Landmarks are seen in the drawing, so both vertices of the pair must face the viewer; fall
  // back to all pairs if none does (e.g. a landmark drawn on the silhouette).
  for (double min_nz : {0.0, -2.0}) {
    double best = std::numeric_limits<double>::infinity();
    int arg = -1;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      const int w = mirror[static_cast<size_t>(v)];
      if (w == v || normals(v, 2) < min_nz || normals(w, 2) < min_nz) continue;
      const double c = (mesh.V.row(v).head<2>().transpose() - first).squaredNorm() +
                       (mesh.V.row(w).head<2>().transpose() - second).squaredNorm();
      if (c < best) {
        best = c;
        arg = static_cast<int>(v);
      }
    }
    if (arg >= 0)
      return solve_symmetric_landmarks_for_pair(mesh, plane, arg, mirror[static_cast<size_t>(arg)],
                                                first, second, options);
  }
  return {};
}

}  // namespace cs
