#include "pipeline/core/mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <unordered_map>

namespace cs {

Eigen::MatrixX2i mesh_edges(const Eigen::MatrixX3i& F) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Eigen::MatrixX2i E(static_cast<Eigen::Index>(edges.size()), 2);
  for (size_t i = 0; i < edges.size(); ++i) {
    E(static_cast<Eigen::Index>(i), 0) = edges[i].first;
    E(static_cast<Eigen::Index>(i), 1) = edges[i].second;
  }
  return E;
}

std::vector<std::vector<int>> vertex_neighbors(const Eigen::MatrixX3i& F, int num_vertices) {
  std::vector<std::vector<int>> nbrs(static_cast<size_t>(num_vertices));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      nbrs[static_cast<size_t>(a)].push_back(b);
      nbrs[static_cast<size_t>(b)].push_back(a);
    }
  }
  for (auto& n : nbrs) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nbrs;
}

void vertex_normals_and_areas(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                              Eigen::MatrixX3d& normals, Eigen::VectorXd& areas) {
  normals = Eigen::MatrixX3d::Zero(V.rows(), 3);
  areas = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d area_normal = 0.5 * (b - a).cross(c - a);  // length = face area
    const double area = area_normal.norm();
    for (int k = 0; k < 3; ++k) {
      normals.row(F(f, k)) += area_normal.transpose();
      areas(F(f, k)) += area / 3.0;
    }
  }
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double n = normals.row(i).norm();
    if (n > 0) normals.row(i) /= n;
  }
}

Eigen::MatrixX3d face_normals(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  Eigen::MatrixX3d N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    N.row(f) = len > 0 ? Eigen::RowVector3d(n.transpose() / len) : Eigen::RowVector3d::Zero();
  }
  return N;
}

std::vector<double> surface_depths_along_z(const TriMesh& mesh, const Eigen::Vector2d& q) {
  std::vector<double> depths;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    // Barycentric coordinates of q in the projected triangle.
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-15) continue;
    const double l1 = ((q.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (q.y() - a.y())) / det;
    const double l2 = ((b.x() - a.x()) * (q.y() - a.y()) - (q.x() - a.x()) * (b.y() - a.y())) / det;
    const double l0 = 1.0 - l1 - l2;
    constexpr double eps = -1e-12;
    if (l0 < eps || l1 < eps || l2 < eps) continue;
    depths.push_back(l0 * a.z() + l1 * b.z() + l2 * c.z());
  }
  std::sort(depths.begin(), depths.end(), std::greater<>());
  depths.erase(std::unique(depths.begin(), depths.end(),
                           [](double x, double y) { return std::abs(x - y) < 1e-9; }),
               depths.end());
  return depths;
}

std::optional<Eigen::Vector3d> front_surface_point(const TriMesh& mesh, const Eigen::Vector2d& q) {
  const std::vector<double> depths = surface_depths_along_z(mesh, q);
  if (depths.empty()) return std::nullopt;
  return Eigen::Vector3d(q.x(), q.y(), depths.front());
}

Eigen::VectorXd face_areas(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  Eigen::VectorXd a(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p = V.row(F(f, 0)), q = V.row(F(f, 1)), r = V.row(F(f, 2));
    a(f) = 0.5 * (q - p).cross(r - p).norm();
  }
  return a;
}

double mean_edge_length(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const Eigen::MatrixX2i E = mesh_edges(F);
  if (E.rows() == 0) return 0.0;
  double sum = 0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) sum += (V.row(E(e, 0)) - V.row(E(e, 1))).norm();
  return sum / static_cast<double>(E.rows());
}

Eigen::MatrixX3i face_adjacency(const Eigen::MatrixX3i& F) {
  std::unordered_map<std::int64_t, int> directed;
  directed.reserve(static_cast<size_t>(F.rows()) * 3);
  auto key = [](int a, int b) {
    return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
  };
  std::unordered_map<std::int64_t, int> count;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      directed[key(F(f, k), F(f, (k + 1) % 3))] = f;
      ++count[key(std::min(F(f, k), F(f, (k + 1) % 3)), std::max(F(f, k), F(f, (k + 1) % 3)))];
    }
  Eigen::MatrixX3i A = Eigen::MatrixX3i::Constant(F.rows(), 3, -1);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (count[key(std::min(a, b), std::max(a, b))] != 2) continue;
      const auto it = directed.find(key(b, a));
      if (it != directed.end()) A(f, k) = it->second;
    }
  return A;
}

}  // namespace cs
