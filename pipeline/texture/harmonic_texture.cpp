#include "pipeline/texture/harmonic_texture.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <queue>

namespace cs {
namespace {
using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;
}  // namespace

SpMat texture_laplacian(const TriMesh& mesh, const HarmonicTextureOptions& options) {
  const int n = static_cast<int>(mesh.V.rows());
  // Half the cotangent of the angle opposite each edge, summed per undirected edge (i < j) by
  // setFromTriplets.
  std::vector<Triplet> half;
  half.reserve(static_cast<size_t>(3 * mesh.F.rows()));
  for (int f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int o = mesh.F(f, k), i = mesh.F(f, (k + 1) % 3), j = mesh.F(f, (k + 2) % 3);
      const Eigen::Vector3d a = mesh.V.row(i) - mesh.V.row(o), b = mesh.V.row(j) - mesh.V.row(o);
      const double sine = a.cross(b).norm(), cosine = a.dot(b);
      double cot =
          sine > 0 ? cosine / sine : (cosine >= 0 ? options.max_cotangent : -options.max_cotangent);
      cot = std::clamp(cot, -options.max_cotangent, options.max_cotangent);
      half.emplace_back(std::min(i, j), std::max(i, j), 0.5 * cot);
    }
  }
  SpMat upper(n, n);
  upper.setFromTriplets(half.begin(), half.end());
  double mean = 0;
  for (int k = 0; k < upper.outerSize(); ++k)
    for (SpMat::InnerIterator it(upper, k); it; ++it) mean += std::abs(it.value());
  mean = upper.nonZeros() > 0 ? mean / static_cast<double>(upper.nonZeros()) : 1.0;
  const double floor = std::max(options.min_weight_fraction * mean, 1e-12);
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(upper.nonZeros()) * 4);
  for (int k = 0; k < upper.outerSize(); ++k)
    for (SpMat::InnerIterator it(upper, k); it; ++it) {
      const int i = static_cast<int>(it.row()), j = static_cast<int>(it.col());
      const double w = std::max(it.value(), floor);
      t.emplace_back(i, j, -w);
      t.emplace_back(j, i, -w);
      t.emplace_back(i, i, w);
      t.emplace_back(j, j, w);
    }
  SpMat L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

HarmonicTextureCoords harmonic_texture_coords(const TriMesh& mesh,
                                              const std::vector<ProjectionConstraint>& constraints,
                                              const HarmonicTextureOptions& options) {
  HarmonicTextureCoords out;
  const int n = static_cast<int>(mesh.V.rows());
  out.coords = mesh.V.leftCols<2>();
  out.fixed.assign(static_cast<size_t>(n), 0);
  if (n == 0) return out;
  if ((mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n)) ||
      !mesh.V.allFinite()) {
    out.error = "harmonic texture: the mesh has invalid faces or non-finite positions";
    return out;
  }
  Eigen::MatrixX2d target_sum = Eigen::MatrixX2d::Zero(n, 2);
  std::vector<int> target_count(static_cast<size_t>(n), 0);
  for (const auto& c : constraints) {
    if (c.vertex < 0 || c.vertex >= n || !c.target.allFinite()) {
      out.error = "harmonic texture: constraint on vertex " + std::to_string(c.vertex) +
                  " is outside the mesh or not finite";
      return out;
    }
    target_sum.row(c.vertex) += c.target.transpose();
    ++target_count[static_cast<size_t>(c.vertex)];
  }
  for (int v = 0; v < n; ++v) {
    if (target_count[static_cast<size_t>(v)] == 0) continue;
    out.fixed[static_cast<size_t>(v)] = 1;
    out.coords.row(v) = target_sum.row(v) / target_count[static_cast<size_t>(v)];
  }

  // Free components that touch no fixed vertex have no boundary condition: keep the projection.
  const auto neighbours = vertex_neighbors(mesh.F, n);
  std::vector<uint8_t> anchored(static_cast<size_t>(n), 0);
  std::queue<int> queue;
  for (int v = 0; v < n; ++v)
    if (out.fixed[static_cast<size_t>(v)]) {
      anchored[static_cast<size_t>(v)] = 1;
      queue.push(v);
    }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop();
    for (int w : neighbours[static_cast<size_t>(v)])
      if (!anchored[static_cast<size_t>(w)]) {
        anchored[static_cast<size_t>(w)] = 1;
        queue.push(w);
      }
  }
  std::vector<int> free_index(static_cast<size_t>(n), -1);
  int num_free = 0;
  for (int v = 0; v < n; ++v) {
    if (out.fixed[static_cast<size_t>(v)]) continue;
    if (anchored[static_cast<size_t>(v)])
      free_index[static_cast<size_t>(v)] = num_free++;
    else
      ++out.unanchored_vertices;
  }
  if (num_free == 0) return out;

  // L_ff x_f = -L_fc x_c.
  const SpMat L = texture_laplacian(mesh, options);
  std::vector<Triplet> t;
  Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(num_free, 2);
  for (int col = 0; col < L.outerSize(); ++col) {
    const int fc = free_index[static_cast<size_t>(col)];
    for (SpMat::InnerIterator it(L, col); it; ++it) {
      const int fr = free_index[static_cast<size_t>(it.row())];
      if (fr < 0) continue;
      if (fc >= 0)
        t.emplace_back(fr, fc, it.value());
      else if (out.fixed[static_cast<size_t>(col)])
        rhs.row(fr) -= it.value() * out.coords.row(col);
    }
  }
  SpMat A(num_free, num_free);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<SpMat> solver(A);
  if (solver.info() != Eigen::Success) {
    out.error = "harmonic texture: the Laplace system could not be factorised";
    return out;
  }
  const Eigen::MatrixX2d x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) {
    out.error = "harmonic texture: the Laplace solve failed";
    return out;
  }
  for (int v = 0; v < n; ++v)
    if (free_index[static_cast<size_t>(v)] >= 0)
      out.coords.row(v) = x.row(free_index[static_cast<size_t>(v)]);
  return out;
}

}  // namespace cs
