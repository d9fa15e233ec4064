#include "pipeline/assembly/disc_parameterization.h"

#include "pipeline/core/mesh.h"

#include <Eigen/Geometry>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <map>

namespace cs {

std::vector<double> arc_length_angles(const Eigen::MatrixX3d& V, const std::vector<int>& boundary) {
  const size_t n = boundary.size();
  std::vector<double> cumulative(n + 1, 0.0);
  for (size_t k = 0; k < n; ++k)
    cumulative[k + 1] = cumulative[k] + (V.row(boundary[(k + 1) % n]) - V.row(boundary[k])).norm();
  std::vector<double> angles(n, 0.0);
  if (cumulative[n] <= 0) return angles;
  for (size_t k = 0; k < n; ++k) angles[k] = 2 * M_PI * cumulative[k] / cumulative[n];
  return angles;
}

int count_flipped_triangles(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F) {
  int flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = uv.row(F(f, 0)), b = uv.row(F(f, 1)), c = uv.row(F(f, 2));
    const Eigen::Vector2d e1 = b - a, e2 = c - a;
    if (e1.x() * e2.y() - e1.y() * e2.x() <= 0) ++flipped;
  }
  return flipped;
}

DiscParameterization::DiscParameterization(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                           const std::vector<int>& boundary,
                                           const DiscMapOptions& options)
    : F_(F), boundary_(boundary), num_vertices_(V.rows()) {
  if (F.rows() == 0 || boundary.size() < 3) {
    error_ = "disc map: no faces or a boundary of fewer than 3 vertices";
    return;
  }
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) {
    error_ = "disc map: face index out of range";
    return;
  }
  std::vector<char> used(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) used[static_cast<size_t>(F(f, c))] = 1;
  std::vector<int> boundary_slot(static_cast<size_t>(V.rows()), -1);
  for (size_t k = 0; k < boundary.size(); ++k) {
    const int b = boundary[k];
    if (b < 0 || b >= V.rows() || !used[static_cast<size_t>(b)] ||
        boundary_slot[static_cast<size_t>(b)] >= 0) {
      error_ = "disc map: boundary vertex repeated or not on the faces";
      return;
    }
    boundary_slot[static_cast<size_t>(b)] = static_cast<int>(k);
  }
  const Eigen::Index num_used = std::count(used.begin(), used.end(), 1);
  const Eigen::Index num_edges = mesh_edges(F).rows();
  if (num_used - num_edges + F.rows() != 1) {
    error_ = "disc map: the faces are not a topological disc";
    return;
  }
  local_.assign(static_cast<size_t>(V.rows()), -1);
  for (int v = 0; v < V.rows(); ++v)
    if (used[static_cast<size_t>(v)] && boundary_slot[static_cast<size_t>(v)] < 0) {
      local_[static_cast<size_t>(v)] = static_cast<int>(interior_.size());
      interior_.push_back(v);
    }

  // Edge weights w_ij (row i), accumulated per face corner.
  std::vector<std::map<int, double>> weights(static_cast<size_t>(V.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int i = F(f, c), j = F(f, (c + 1) % 3), k = F(f, (c + 2) % 3);
      const Eigen::Vector3d pi = V.row(i), pj = V.row(j), pk = V.row(k);
      switch (options.weights) {
        case DiscWeights::kMeanValue: {
          const Eigen::Vector3d eij = pj - pi, eik = pk - pi;
          const double lij = eij.norm(), lik = eik.norm();
          if (lij <= 0 || lik <= 0) break;
          const double angle = std::atan2(eij.cross(eik).norm(), eij.dot(eik));
          const double t = std::tan(0.5 * angle);
          weights[static_cast<size_t>(i)][j] += t / lij;
          weights[static_cast<size_t>(i)][k] += t / lik;
          break;
        }
        case DiscWeights::kCotangent: {
          // The angle at i weighs the opposite edge (j, k), symmetrically.
          const Eigen::Vector3d a = pj - pi, b = pk - pi;
          const double area2 = a.cross(b).norm();
          if (area2 <= 0) break;
          const double half_cot = 0.5 * a.dot(b) / area2;
          weights[static_cast<size_t>(j)][k] += half_cot;
          weights[static_cast<size_t>(k)][j] += half_cot;
          break;
        }
        case DiscWeights::kUniform:
          weights[static_cast<size_t>(i)][j] = 1.0;
          weights[static_cast<size_t>(j)][i] = 1.0;
          break;
      }
    }

  const Eigen::Index n = static_cast<Eigen::Index>(interior_.size());
  to_boundary_.resize(interior_.size());
  std::vector<Eigen::Triplet<double>> triplets;
  for (Eigen::Index r = 0; r < n; ++r) {
    const int i = interior_[static_cast<size_t>(r)];
    double diagonal = 0;
    for (const auto& [j, w] : weights[static_cast<size_t>(i)]) {
      diagonal += w;
      if (local_[static_cast<size_t>(j)] >= 0)
        triplets.emplace_back(r, local_[static_cast<size_t>(j)], -w);
      else
        to_boundary_[static_cast<size_t>(r)].emplace_back(boundary_slot[static_cast<size_t>(j)], w);
    }
    triplets.emplace_back(r, r, diagonal);
  }
  if (n == 0) return;
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  solver_ = std::make_unique<Eigen::SparseLU<Eigen::SparseMatrix<double>>>();
  solver_->analyzePattern(A);
  solver_->factorize(A);
  if (solver_->info() != Eigen::Success) error_ = "disc map: singular system";
}

DiscParameterization::~DiscParameterization() = default;

DiscMap DiscParameterization::map(const std::vector<double>& boundary_angles) const {
  DiscMap out;
  if (!error_.empty()) {
    out.error = error_;
    return out;
  }
  if (boundary_angles.size() != boundary_.size()) {
    out.error = "disc map: one angle per boundary vertex expected";
    return out;
  }
  for (size_t k = 1; k < boundary_angles.size(); ++k)
    if (!(boundary_angles[k] > boundary_angles[k - 1])) {
      out.error = "disc map: boundary angles must increase strictly";
      return out;
    }
  if (!(boundary_angles.back() - boundary_angles.front() < 2 * M_PI)) {
    out.error = "disc map: boundary angles must span less than a turn";
    return out;
  }
  out.uv = Eigen::MatrixX2d::Zero(num_vertices_, 2);
  Eigen::MatrixX2d circle(static_cast<Eigen::Index>(boundary_.size()), 2);
  for (size_t k = 0; k < boundary_.size(); ++k) {
    circle.row(static_cast<Eigen::Index>(k)) << std::cos(boundary_angles[k]),
        std::sin(boundary_angles[k]);
    out.uv.row(boundary_[k]) = circle.row(static_cast<Eigen::Index>(k));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(interior_.size());
  if (n > 0) {
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n, 2);
    for (Eigen::Index r = 0; r < n; ++r)
      for (const auto& [k, w] : to_boundary_[static_cast<size_t>(r)])
        rhs.row(r) += w * circle.row(k);
    const Eigen::MatrixX2d x = solver_->solve(rhs);
    if (solver_->info() != Eigen::Success || !x.allFinite()) {
      out.error = "disc map: solve failed";
      return out;
    }
    for (Eigen::Index r = 0; r < n; ++r) out.uv.row(interior_[static_cast<size_t>(r)]) = x.row(r);
  }
  out.flipped_triangles = count_flipped_triangles(out.uv, F_);
  return out;
}

}  // namespace cs
