// SymmetricFiberMeshSolver (fibermesh_solver.h): set-up (the Laplacians and Eq. 1, the plane
// frame, the constraints) and the alternating Eq. 1 / Eq. 2 solve. The Eq. 2 systems (patterns,
// assembly, factorisation) are in fibermesh_system.cpp.
#include "pipeline/modeling/fibermesh_solver.h"

#include <algorithm>
#include <cmath>

namespace cs {
namespace {
using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;
}  // namespace

SymmetricFiberMeshSolver::SymmetricFiberMeshSolver(const SymmetricPartMesh& topology,
                                                   const FiberMeshOptions& options)
    : topo_(topology), options_(options) {
  const int n = topo_.num_vertices();
  edges_ = mesh_edges(topo_.F);
  const auto& nbrs = topo_.neighbors;
  std::vector<Triplet> smooth, graph;
  for (int i = 0; i < n; ++i) {
    const auto& ni = nbrs[static_cast<size_t>(i)];
    const double deg = static_cast<double>(ni.size());
    smooth.emplace_back(i, i, 1.0);
    graph.emplace_back(i, i, deg);
    for (int j : ni) {
      smooth.emplace_back(i, j, -1.0 / deg);
      graph.emplace_back(i, j, -1.0);
    }
  }
  SpMat smoothing(n, n);
  smoothing.setFromTriplets(smooth.begin(), smooth.end());
  edge_laplacian_.resize(n, n);
  edge_laplacian_.setFromTriplets(graph.begin(), graph.end());
  shape_laplacian_ = edge_laplacian_;
  shape_laplacian_t_ = shape_laplacian_.transpose();
  num_ab_ = topo_.num_seam + topo_.num_side;
  num_c_ = topo_.num_side;
  // Folded Eq. 1 matrix F^T (L^T L + I) F, F mapping seam + one side onto all vertices.
  const SpMat LtL = SpMat(smoothing.transpose()) * smoothing;
  std::vector<Triplet> folded;
  folded.reserve(static_cast<size_t>(LtL.nonZeros() + n));
  for (int col = 0; col < LtL.outerSize(); ++col)
    for (SpMat::InnerIterator it(LtL, col); it; ++it)
      folded.emplace_back(fold(static_cast<int>(it.row())), fold(col), it.value());
  for (int i = 0; i < n; ++i) folded.emplace_back(fold(i), fold(i), 1.0);
  eq1_matrix_.resize(num_ab_, num_ab_);
  eq1_matrix_.setFromTriplets(folded.begin(), folded.end());
  eq1_matrix_.makeCompressed();
  eq1_solver_.compute(eq1_matrix_);
  failed_ = eq1_solver_.info() != Eigen::Success;
  set_plane(Plane{});
}

Eigen::VectorXd SymmetricFiberMeshSolver::smooth_symmetric(const Eigen::VectorXd& values) const {
  Eigen::VectorXd folded = Eigen::VectorXd::Zero(num_ab_);
  for (Eigen::Index v = 0; v < values.size(); ++v) folded[fold(static_cast<int>(v))] += values[v];
  const Eigen::VectorXd solved = eq1_solver_.solve(folded);
  Eigen::VectorXd out(values.size());
  for (Eigen::Index v = 0; v < values.size(); ++v) out[v] = solved[fold(static_cast<int>(v))];
  return out;
}

void SymmetricFiberMeshSolver::set_plane(const Plane& plane) {
  plane_ = plane;
  plane_.normal.normalize();
  const Eigen::Vector3d n = plane_.normal;
  const Eigen::Vector3d horizontal(-n.y(), n.x(), 0.0);
  e1_ = horizontal.norm() > 1e-12 ? Eigen::Vector3d(horizontal.normalized())
                                  : Eigen::Vector3d::UnitX();
  e2_ = n.cross(e1_);
  origin_ = plane_.point_on_plane();
  e1_xy_ = e1_.head<2>();
  f_xy_ = Eigen::Vector2d(-e1_xy_.y(), e1_xy_.x());
  beta_ = e2_.head<2>().dot(f_xy_);
  gamma_ = n.head<2>().dot(f_xy_);
  reserved_.clear();
  system_dirty_ = true;
  factors_reusable_ = false;
}

void SymmetricFiberMeshSolver::reserve_coupling(const std::vector<int>& vertices) {
  reserved_.resize(static_cast<size_t>(num_c_), 0);
  for (int v : vertices)
    if (v >= 0 && v < topo_.num_vertices() && !topo_.is_seam(v))
      reserved_[static_cast<size_t>(fold(v) - topo_.num_seam)] = 1;
}

void SymmetricFiberMeshSolver::set_constraints(const std::vector<ProjectionConstraint>& c,
                                               int weight_count) {
  bool same_set = c.size() == constraints_.size();
  for (size_t i = 0; same_set && i < c.size(); ++i)
    same_set = c[i].vertex == constraints_[i].vertex;
  constraints_ = c;
  if (weight_count != weight_count_) system_dirty_ = true;
  weight_count_ = weight_count;
  if (!same_set) {
    system_dirty_ = true;
    constraint_bias_.assign(c.size(), Eigen::Vector2d::Zero());
  }
}

void SymmetricFiberMeshSolver::set_thickness(double k) {
  if (k == options_.thickness) return;
  options_.thickness = k;
  system_dirty_ = true;
  factors_reusable_ = false;
}

void SymmetricFiberMeshSolver::set_reference_shape(const Eigen::MatrixX3d& V) {
  const int n = topo_.num_vertices();
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(topo_.F.rows()) * 6);
  for (Eigen::Index f = 0; f < topo_.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = topo_.F(f, k), j = topo_.F(f, (k + 1) % 3), o = topo_.F(f, (k + 2) % 3);
      const Eigen::Vector3d a = V.row(i) - V.row(o), b = V.row(j) - V.row(o);
      const double cross = a.cross(b).norm();
      const double cot = cross > 1e-12 ? a.dot(b) / cross : 0.0;
      const double w = std::max(0.5 * cot, 1e-3);  // obtuse angles clamped: weights stay positive
      t.emplace_back(i, j, w);
      t.emplace_back(j, i, w);
    }
  }
  SpMat W(n, n);
  W.setFromTriplets(t.begin(), t.end());
  const Eigen::VectorXd row_sum = W * Eigen::VectorXd::Ones(n);
  std::vector<Triplet> l;
  l.reserve(static_cast<size_t>(W.nonZeros() + n));
  for (int k = 0; k < W.outerSize(); ++k)
    for (SpMat::InnerIterator it(W, k); it; ++it) {
      const double deg = edge_laplacian_.coeff(it.row(), it.row());
      l.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()),
                     -deg * it.value() / row_sum[it.row()]);
    }
  for (int i = 0; i < n; ++i) l.emplace_back(i, i, edge_laplacian_.coeff(i, i));
  shape_laplacian_.resize(n, n);
  shape_laplacian_.setFromTriplets(l.begin(), l.end());
  shape_laplacian_t_ = shape_laplacian_.transpose();
  rebuild_scalar_matrices();
}

void SymmetricFiberMeshSolver::add_projection_terms(const std::vector<Eigen::Vector2d>& targets,
                                                    Eigen::VectorXd& rhs_a,
                                                    Eigen::VectorXd& rhs_bc) const {
  const int ns = topo_.num_seam;
  for (size_t k = 0; k < constraints_.size(); ++k) {
    const int v = constraints_[k].vertex;
    const int p = fold(v);
    const double t1 = targets[k].dot(e1_xy_), t2 = targets[k].dot(f_xy_);
    rhs_a[a_index_[static_cast<size_t>(p)]] += options_.alpha_p * t1;
    rhs_bc[b_index_[static_cast<size_t>(p)]] += options_.alpha_p * beta_ * t2;
    if (!topo_.is_seam(v))
      rhs_bc[c_index_[static_cast<size_t>(p - ns)]] +=
          options_.alpha_p * gamma_ * t2 * (topo_.is_front(v) ? 1.0 : -1.0);
  }
}

Eigen::VectorXd SymmetricFiberMeshSolver::solve_bc(const Eigen::VectorXd& rhs) const {
  if (!planar_) return bc_solver_.solve(rhs);
  Eigen::VectorXd rb(num_ab_), rc(num_c_);
  for (int p = 0; p < num_ab_; ++p) rb[p] = rhs[b_index_[static_cast<size_t>(p)]];
  for (int q = 0; q < num_c_; ++q) rc[q] = rhs[c_index_[static_cast<size_t>(q)]];
  const Eigen::VectorXd xb = a_solver_.solve(rb), xc = c_solver_.solve(rc);
  Eigen::VectorXd x(rhs.size());
  for (int p = 0; p < num_ab_; ++p) x[b_index_[static_cast<size_t>(p)]] = xb[p];
  for (int q = 0; q < num_c_; ++q) x[c_index_[static_cast<size_t>(q)]] = xc[q];
  return x;
}

Eigen::Vector2d SymmetricFiberMeshSolver::projection(int v, const Eigen::VectorXd& a,
                                                     const Eigen::VectorXd& bc) const {
  const int p = fold(v);
  double t2 = beta_ * bc[b_index_[static_cast<size_t>(p)]];
  if (!topo_.is_seam(v))
    t2 += gamma_ * (topo_.is_front(v) ? 1.0 : -1.0) *
          bc[c_index_[static_cast<size_t>(p - topo_.num_seam)]];
  return a[a_index_[static_cast<size_t>(p)]] * e1_xy_ + t2 * f_xy_;
}

Eigen::MatrixX3d SymmetricFiberMeshSolver::solve(const Eigen::MatrixX3d& start, int iterations,
                                                 int multiplier_steps) {
  if (iterations <= 0) iterations = options_.iterations;
  if (multiplier_steps < 0) multiplier_steps = options_.multiplier_steps;
  Eigen::MatrixX3d V = start;
  if (failed_) return V;
  if (system_dirty_) rebuild_system();
  if (failed_) return V;
  const int nv = topo_.num_vertices(), ns = topo_.num_seam;
  const Eigen::Index ne = edges_.rows();
  Eigen::Matrix3d frame;
  frame << e1_, e2_, plane_.normal;
  Eigen::MatrixX3d normals, delta(nv, 3), g(nv, 3);
  Eigen::VectorXd areas, c_now(nv), e_now(nv), e_count(nv);
  Eigen::VectorXd rhs_a(num_ab_), rhs_bc(num_ab_ + num_c_);
  for (int iter = 0; iter < iterations; ++iter) {
    // Eq. 1: current Laplacian magnitudes (signed along the normal, per unit area) and mean
    // incident edge lengths, smoothed with the graph Laplacian.
    vertex_normals_and_areas(V, topo_.F, normals, areas);
    const Eigen::MatrixX3d LV = shape_laplacian_ * V;
    for (int i = 0; i < nv; ++i)
      c_now[i] = areas[i] > 0 ? LV.row(i).dot(normals.row(i)) / areas[i] : 0.0;
    e_now.setZero();
    e_count.setZero();
    for (Eigen::Index e = 0; e < ne; ++e) {
      const double len = (V.row(edges_(e, 0)) - V.row(edges_(e, 1))).norm();
      e_now[edges_(e, 0)] += len;
      e_now[edges_(e, 1)] += len;
      e_count[edges_(e, 0)] += 1;
      e_count[edges_(e, 1)] += 1;
    }
    e_now = e_now.cwiseQuotient(e_count.cwiseMax(1.0));
    const Eigen::VectorXd c = smooth_symmetric(c_now);
    const Eigen::VectorXd e_len = smooth_symmetric(e_now);

    // Eq. 2: gradient terms of E_c and E_e in the drawing frame, then in the plane frame.
    for (int i = 0; i < nv; ++i) delta.row(i) = areas[i] * c[i] * normals.row(i);
    g.noalias() = alpha_c_ * (shape_laplacian_t_ * delta);
    for (Eigen::Index e = 0; e < ne; ++e) {
      const int a = edges_(e, 0), b = edges_(e, 1);
      Eigen::RowVector3d d = V.row(a) - V.row(b);
      const double len = d.norm();
      if (len > 0) d /= len;
      const Eigen::RowVector3d eta = options_.alpha_e * 0.5 * (e_len[a] + e_len[b]) * d;
      g.row(a) += eta;
      g.row(b) -= eta;
    }
    const Eigen::MatrixX3d gl = g * frame;
    rhs_a.setZero();
    rhs_bc.setZero();
    for (int v = 0; v < nv; ++v) {
      const int p = fold(v);
      rhs_a[a_index_[static_cast<size_t>(p)]] += gl(v, 0);
      rhs_bc[b_index_[static_cast<size_t>(p)]] += gl(v, 1);
      if (!topo_.is_seam(v))
        rhs_bc[c_index_[static_cast<size_t>(p - ns)]] +=
            (topo_.is_front(v) ? 1.0 : -1.0) * gl(v, 2);
    }
    // Method of multipliers: the penalty alpha_p alone leaves each projection short of its
    // target by what the other terms pull; carrying the residual over as a target offset drives
    // it to zero with the same factorisation. The offsets y that make the projections exact solve
    // S y = h with S = alpha_p P K^-1 P^T (symmetric positive semi-definite, eigenvalues in
    // [0, 1)): one step per alternation is a Richardson step on it, and the last alternation
    // takes conjugate-gradient steps, each one back-substitution, until every projection is
    // within multiplier_tolerance (the plain step contracts by only about 0.8 per step).
    const size_t m = constraints_.size();
    std::vector<Eigen::Vector2d> targets(m);
    for (size_t k = 0; k < m; ++k)
      targets[k] = constraints_[k].target + constraint_bias_[k] - origin_.head<2>();
    Eigen::VectorXd ra = rhs_a, rbc = rhs_bc;
    add_projection_terms(targets, ra, rbc);
    Eigen::VectorXd a = a_solver_.solve(ra);
    Eigen::VectorXd bc = solve_bc(rbc);
    std::vector<Eigen::Vector2d> residual(m);
    for (size_t k = 0; k < m; ++k)
      residual[k] =
          constraints_[k].target - origin_.head<2>() - projection(constraints_[k].vertex, a, bc);
    auto max_abs = [&](const std::vector<Eigen::Vector2d>& r) {
      double mx = 0;
      for (const auto& x : r) mx = std::max(mx, x.lpNorm<Eigen::Infinity>());
      return mx;
    };
    auto dot = [&](const std::vector<Eigen::Vector2d>& x, const std::vector<Eigen::Vector2d>& y) {
      double d = 0;
      for (size_t k = 0; k < m; ++k) d += x[k].dot(y[k]);
      return d;
    };
    const bool last = iter + 1 == iterations;
    if (!last || multiplier_steps == 0) {
      for (size_t k = 0; k < m; ++k) constraint_bias_[k] += residual[k];
    } else {
      std::vector<Eigen::Vector2d> direction = residual, image(m);
      double rr = dot(residual, residual);
      for (int step = 0; step < multiplier_steps; ++step) {
        if (max_abs(residual) <= options_.multiplier_tolerance) break;
        Eigen::VectorXd da = Eigen::VectorXd::Zero(num_ab_),
                        dbc = Eigen::VectorXd::Zero(rhs_bc.size());
        add_projection_terms(direction, da, dbc);
        da = a_solver_.solve(da);
        dbc = solve_bc(dbc);
        for (size_t k = 0; k < m; ++k) image[k] = projection(constraints_[k].vertex, da, dbc);
        const double curvature = dot(direction, image);
        if (!(curvature > 0)) break;
        const double step_length = rr / curvature;
        a += step_length * da;
        bc += step_length * dbc;
        for (size_t k = 0; k < m; ++k) {
          constraint_bias_[k] += step_length * direction[k];
          residual[k] -= step_length * image[k];
        }
        const double rr_next = dot(residual, residual);
        for (size_t k = 0; k < m; ++k) direction[k] = residual[k] + (rr_next / rr) * direction[k];
        rr = rr_next;
      }
    }
    for (int v = 0; v < nv; ++v) {
      const int p = fold(v);
      double cn = 0.0;
      if (!topo_.is_seam(v))
        cn = (topo_.is_front(v) ? 1.0 : -1.0) * bc[c_index_[static_cast<size_t>(p - ns)]];
      V.row(v) = (origin_ + a[a_index_[static_cast<size_t>(p)]] * e1_ +
                  bc[b_index_[static_cast<size_t>(p)]] * e2_ + cn * plane_.normal)
                     .transpose();
    }
  }
  return V;
}

}  // namespace cs
