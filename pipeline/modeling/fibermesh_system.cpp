// The Eq. 2 systems of SymmetricFiberMeshSolver (fibermesh_solver.h): their sparsity patterns,
// the assembly of their values, their factorisation and its rank-one updates (UpdatableLDLT).
#include "pipeline/modeling/fibermesh_solver.h"

#include "pipeline/modeling/concurrent_pair.h"

#include <algorithm>
#include <cmath>

namespace cs {
namespace {
using Triplet = Eigen::Triplet<double>;
using SpMat = Eigen::SparseMatrix<double>;

int value_slot(const SpMat& m, int row, int col) {
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  const int* pos = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
  return static_cast<int>(pos - inner);
}

// Rank-one terms absorbed before the factors are recomputed from the matrix.
constexpr int kMaxRankOneTerms = 256;
}  // namespace

bool UpdatableLDLT::rank_one_update(const std::vector<std::pair<int, double>>& u, double sigma) {
  const int n = static_cast<int>(m_matrix.rows());
  if (work_.size() != n) {
    work_ = Eigen::VectorXd::Zero(n);
    on_path_.assign(static_cast<size_t>(n), 0);
  }
  // w = P u; the entries of L^-1 w lie on the elimination-tree paths from w's entries to the root.
  path_.clear();
  for (const auto& [row, value] : u) {
    const int k = m_P.size() > 0 ? m_P.indices()[row] : row;
    work_[k] += value;
    for (int j = k; j >= 0 && !on_path_[static_cast<size_t>(j)]; j = m_parent[j]) {
      on_path_[static_cast<size_t>(j)] = 1;
      path_.push_back(j);
    }
  }
  std::sort(path_.begin(), path_.end());  // a column's entries are its ancestors: go upward
  const int* Lp = m_matrix.outerIndexPtr();
  const int* Li = m_matrix.innerIndexPtr();
  double* Lx = m_matrix.valuePtr();
  bool ok = true;
  double alpha = sigma;
  for (int j : path_) {
    on_path_[static_cast<size_t>(j)] = 0;
    const double p = work_[j];
    work_[j] = 0;
    if (!ok || p == 0) continue;
    const double d = m_diag[j], d_new = d + alpha * p * p;
    if (!(d_new > 0)) {
      ok = false;
      continue;
    }
    const double beta = p * alpha / d_new;
    alpha *= d / d_new;
    m_diag[j] = d_new;
    for (int q = Lp[j]; q < Lp[j + 1]; ++q) {
      double& w = work_[Li[q]];
      w -= p * Lx[q];
      Lx[q] += beta * w;
    }
  }
  if (!ok) m_info = Eigen::NumericalIssue;
  return ok;
}

void UpdatableLDLT::analyze_with_order(const Eigen::SparseMatrix<double>& a,
                                       const Eigen::VectorXi& order) {
  const Eigen::Index n = a.rows();
  m_Pinv.resize(n);
  m_Pinv.indices() = order;
  m_P = m_Pinv.inverse();
  CholMatrixType ap(n, n);
  ap.selfadjointView<Eigen::Upper>() = a.selfadjointView<Eigen::Lower>().twistedBy(m_P);
  analyzePattern_preordered(ap, true);
}

void SymmetricFiberMeshSolver::rebuild_scalar_matrices() {
  // The 2-ring pattern of Lc^T Lc contains the 1-ring pattern of D - A.
  SpMat LtL = SpMat(shape_laplacian_.transpose()) * shape_laplacian_;
  LtL.makeCompressed();
  const bool same = patterns_built_ && LtL.nonZeros() == scalar_pattern_.nonZeros();
  ltl_values_.assign(LtL.valuePtr(), LtL.valuePtr() + LtL.nonZeros());
  edge_values_.assign(static_cast<size_t>(LtL.nonZeros()), 0.0);
  for (int col = 0; col < LtL.outerSize(); ++col) {
    SpMat::InnerIterator e(edge_laplacian_, col);
    for (int k = LtL.outerIndexPtr()[col]; k < LtL.outerIndexPtr()[col + 1]; ++k) {
      while (e && e.row() < LtL.innerIndexPtr()[k]) ++e;
      if (e && e.row() == LtL.innerIndexPtr()[k]) edge_values_[static_cast<size_t>(k)] = e.value();
    }
  }
  scalar_pattern_ = std::move(LtL);
  factors_reusable_ = false;
  if (!same) {
    build_a_pattern();
    bc_pattern_built_ = c_pattern_built_ = false;  // built when first needed
    patterns_built_ = true;
  }
  system_dirty_ = true;
}

// Reduced indices: a and b of vertex v at ab(v); c at c(v) with sign s(v) (+1 on the first
// side, -1 on its mirror, none on the symmetry curve). b and c of a vertex are numbered next to
// each other; the factorisation orders the rest.
// The a system's pattern depends only on the scalar pattern: it is analysed once.
void SymmetricFiberMeshSolver::build_a_pattern() {
  const int ns = topo_.num_seam;
  a_index_.assign(static_cast<size_t>(num_ab_), -1);
  b_index_.assign(static_cast<size_t>(num_ab_), -1);
  c_index_.assign(static_cast<size_t>(num_c_), -1);
  int next_bc = 0;
  for (int p = 0; p < num_ab_; ++p) {
    a_index_[static_cast<size_t>(p)] = p;
    b_index_[static_cast<size_t>(p)] = next_bc++;
    if (p >= ns) c_index_[static_cast<size_t>(p - ns)] = next_bc++;
  }
  std::vector<Triplet> ta;
  ta.reserve(static_cast<size_t>(scalar_pattern_.nonZeros()));
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it)
      ta.emplace_back(fold(static_cast<int>(it.row())), fold(col), 1.0);
  a_system_.resize(num_ab_, num_ab_);
  a_system_.setFromTriplets(ta.begin(), ta.end());
  a_system_.makeCompressed();
  a_slot_.assign(static_cast<size_t>(scalar_pattern_.nonZeros()), -1);
  size_t k = 0;
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it, ++k)
      a_slot_[k] = value_slot(a_system_, fold(static_cast<int>(it.row())), fold(col));
  a_diag_.resize(static_cast<size_t>(num_ab_));
  for (int p = 0; p < num_ab_; ++p) a_diag_[static_cast<size_t>(p)] = value_slot(a_system_, p, p);
  // Eq. 1's matrix has the same folded 2-ring pattern: its AMD ordering serves here as well.
  const bool same_pattern =
      eq1_matrix_.nonZeros() == a_system_.nonZeros() && eq1_matrix_.rows() == a_system_.rows() &&
      std::equal(a_system_.outerIndexPtr(), a_system_.outerIndexPtr() + num_ab_ + 1,
                 eq1_matrix_.outerIndexPtr()) &&
      std::equal(a_system_.innerIndexPtr(), a_system_.innerIndexPtr() + a_system_.nonZeros(),
                 eq1_matrix_.innerIndexPtr());
  if (same_pattern && eq1_solver_.elimination_order().size() == num_ab_)
    a_solver_.analyze_with_order(a_system_, eq1_solver_.elimination_order());
  else
    a_solver_.analyzePattern(a_system_);
}

// In the drawing plane (beta = 1, gamma = 0) b and c decouple: b's matrix is the a system's, and
// c (one side's normal coordinates, zero on the symmetry curve) has a system of its own with a
// fixed pattern. The base shape is then solved with two factorisations of half the size.
void SymmetricFiberMeshSolver::build_c_pattern() {
  const int ns = topo_.num_seam;
  std::vector<Triplet> tc;
  tc.reserve(static_cast<size_t>(scalar_pattern_.nonZeros()));
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it) {
      const int i = static_cast<int>(it.row());
      if (!topo_.is_seam(i) && !topo_.is_seam(col))
        tc.emplace_back(fold(i) - ns, fold(col) - ns, 1.0);
    }
  c_system_.resize(num_c_, num_c_);
  c_system_.setFromTriplets(tc.begin(), tc.end());
  c_system_.makeCompressed();
  c_slot_.assign(static_cast<size_t>(scalar_pattern_.nonZeros()), -1);
  size_t k = 0;
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it, ++k) {
      const int i = static_cast<int>(it.row());
      if (!topo_.is_seam(i) && !topo_.is_seam(col))
        c_slot_[k] = value_slot(c_system_, fold(i) - ns, fold(col) - ns);
    }
  // c's pattern is the a pattern without the symmetry curve: a's elimination order restricted to
  // the one-side vertices reduces its fill as well, without an ordering of its own.
  const Eigen::VectorXi& a_order = a_solver_.elimination_order();
  if (a_order.size() == num_ab_) {
    Eigen::VectorXi c_order(num_c_);
    int next = 0;
    for (Eigen::Index pos = 0; pos < a_order.size(); ++pos)
      if (a_order[pos] >= ns) c_order[next++] = a_order[pos] - ns;
    c_solver_.analyze_with_order(c_system_, c_order);
  } else {
    c_solver_.analyzePattern(c_system_);
  }
  c_pattern_built_ = true;
}

// The (b, c) system's pattern also depends on which vertices couple b and c.
void SymmetricFiberMeshSolver::build_bc_pattern() {
  const int ns = topo_.num_seam, nside = topo_.num_side;
  auto cidx = [&](int v) {
    return topo_.is_seam(v) ? -1 : (topo_.is_front(v) ? v - ns : v - ns - nside);
  };
  auto ib = [&](int v) { return b_index_[static_cast<size_t>(fold(v))]; };
  auto ic = [&](int v) {
    const int q = cidx(v);
    return q < 0 ? -1 : c_index_[static_cast<size_t>(q)];
  };
  std::vector<Triplet> tbc;
  tbc.reserve(static_cast<size_t>(scalar_pattern_.nonZeros()) * 2);
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it) {
      const int i = static_cast<int>(it.row()), j = static_cast<int>(it.col());
      tbc.emplace_back(ib(i), ib(j), 1.0);
      if (ic(i) >= 0 && ic(j) >= 0) tbc.emplace_back(ic(i), ic(j), 1.0);
    }
  coupled_.resize(static_cast<size_t>(num_c_), 0);
  for (int q = 0; q < num_c_; ++q) {
    if (!coupled_[static_cast<size_t>(q)]) continue;
    const int b = b_index_[static_cast<size_t>(ns + q)], c = c_index_[static_cast<size_t>(q)];
    tbc.emplace_back(b, c, 1.0);
    tbc.emplace_back(c, b, 1.0);
  }
  bc_system_.resize(num_ab_ + num_c_, num_ab_ + num_c_);
  bc_system_.setFromTriplets(tbc.begin(), tbc.end());
  bc_system_.makeCompressed();

  const size_t nnz = static_cast<size_t>(scalar_pattern_.nonZeros());
  bb_slot_.assign(nnz, -1);
  cc_slot_.assign(nnz, -1);
  size_t k = 0;
  for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
    for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it, ++k) {
      const int i = static_cast<int>(it.row()), j = static_cast<int>(it.col());
      bb_slot_[k] = value_slot(bc_system_, ib(i), ib(j));
      if (ic(i) >= 0 && ic(j) >= 0) cc_slot_[k] = value_slot(bc_system_, ic(i), ic(j));
    }
  bb_diag_.resize(static_cast<size_t>(num_ab_));
  for (int p = 0; p < num_ab_; ++p)
    bb_diag_[static_cast<size_t>(p)] =
        value_slot(bc_system_, b_index_[static_cast<size_t>(p)], b_index_[static_cast<size_t>(p)]);
  cc_diag_.resize(static_cast<size_t>(num_c_));
  bc_slot_.resize(static_cast<size_t>(num_c_));
  cb_slot_.resize(static_cast<size_t>(num_c_));
  for (int q = 0; q < num_c_; ++q) {
    const int b = b_index_[static_cast<size_t>(ns + q)], c = c_index_[static_cast<size_t>(q)];
    cc_diag_[static_cast<size_t>(q)] = value_slot(bc_system_, c, c);
    const bool coupled = coupled_[static_cast<size_t>(q)] != 0;
    bc_slot_[static_cast<size_t>(q)] = coupled ? value_slot(bc_system_, b, c) : -1;
    cb_slot_[static_cast<size_t>(q)] = coupled ? value_slot(bc_system_, c, b) : -1;
  }
  bc_solver_.analyzePattern(bc_system_);
  bc_pattern_built_ = true;
  ++analyses_;
  factors_reusable_ = false;
}

void SymmetricFiberMeshSolver::rebuild_system() {
  if (!patterns_built_) rebuild_scalar_matrices();
  // E_p couples b and c only at constrained vertices, and not at all in the drawing plane
  // (gamma = 0). Keeping only those couplings in the pattern leaves two sheets joined along the
  // silhouette, far cheaper to factorise than a pattern coupled everywhere.
  // The pattern is kept while it covers the couplings needed now and they are at least about
  // two thirds of it (a superset costs fill, a new pattern a symbolic analysis): moving targets
  // and adding reserved landmark vertices then reuse it. Otherwise it is rebuilt for exactly the
  // needed couplings: growing it to the union of successive silhouettes while the plane turns
  // saved the analyses but cost more in fill than it saved.
  const bool planar = std::abs(gamma_) <= 1e-12 && std::abs(beta_ - 1.0) <= 1e-12;
  if (planar != planar_) factors_reusable_ = false;
  planar_ = planar;
  if (planar_ && !c_pattern_built_) build_c_pattern();
  std::vector<char> needed(static_cast<size_t>(num_c_), 0);
  if (std::abs(gamma_) > 1e-12) {
    for (const auto& pc : constraints_)
      if (!topo_.is_seam(pc.vertex))
        needed[static_cast<size_t>(fold(pc.vertex) - topo_.num_seam)] = 1;
    for (size_t q = 0; q < reserved_.size(); ++q)
      if (reserved_[q]) needed[q] = 1;
  }
  coupled_.resize(static_cast<size_t>(num_c_), 0);
  int num_needed = 0, num_kept = 0;
  bool covered = true;
  for (size_t q = 0; q < needed.size(); ++q) {
    num_needed += needed[q];
    num_kept += coupled_[q];
    covered = covered && (!needed[q] || coupled_[q]);
  }
  // A new (b, c) pattern is analysed on the second thread, beside the a factorisation.
  const bool new_bc_pattern =
      !planar_ && (!bc_pattern_built_ || !covered || 2 * num_kept > 3 * num_needed + 8);
  if (new_bc_pattern) {
    coupled_ = std::move(needed);
    factors_reusable_ = false;
  }
  const size_t weighted =
      weight_count_ > 0 ? static_cast<size_t>(weight_count_) : constraints_.size();
  const double num_b = static_cast<double>(std::max<size_t>(1, weighted));
  const double alpha_c = options_.thickness * static_cast<double>(edges_.rows()) / num_b;
  if (alpha_c != alpha_c_) factors_reusable_ = false;
  alpha_c_ = alpha_c;
  const int ns = topo_.num_seam;
  double* av = a_system_.valuePtr();
  std::fill(av, av + a_system_.nonZeros(), 0.0);
  const double ap = options_.alpha_p;
  if (planar_) {
    // b uses the a system; c has no projection terms (gamma = 0).
    double* cv = c_system_.valuePtr();
    std::fill(cv, cv + c_system_.nonZeros(), 0.0);
    size_t k = 0;
    for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
      for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it, ++k) {
        const double m = alpha_c_ * ltl_values_[k] + options_.alpha_e * edge_values_[k];
        av[a_slot_[k]] += m;
        if (c_slot_[k] >= 0) {
          const double si = topo_.is_front(static_cast<int>(it.row())) ? 1.0 : -1.0;
          const double sj = topo_.is_front(static_cast<int>(it.col())) ? 1.0 : -1.0;
          cv[c_slot_[k]] += si * sj * m;
        }
      }
    for (const auto& pc : constraints_) av[a_diag_[static_cast<size_t>(fold(pc.vertex))]] += ap;
    system_dirty_ = false;
    if (factors_reusable_ && update_factors()) {
      ++updates_;
      return;
    }
    run_concurrently(
        options_.concurrency, [&] { a_solver_.factorize(a_system_); },
        [&] { c_solver_.factorize(c_system_); });
    failed_ = failed_ || a_solver_.info() != Eigen::Success || c_solver_.info() != Eigen::Success;
    ++factorizations_;
    count_constraints(factored_front_, factored_back_);
    rank_one_terms_ = 0;
    factors_reusable_ = !failed_;
    return;
  }
  {
    size_t k = 0;
    for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
      for (int q = scalar_pattern_.outerIndexPtr()[col];
           q < scalar_pattern_.outerIndexPtr()[col + 1]; ++q, ++k)
        av[a_slot_[k]] += alpha_c_ * ltl_values_[k] + options_.alpha_e * edge_values_[k];
    for (const auto& pc : constraints_) av[a_diag_[static_cast<size_t>(fold(pc.vertex))]] += ap;
  }
  auto fill_bc = [&] {
    if (new_bc_pattern) build_bc_pattern();
    double* bv = bc_system_.valuePtr();
    std::fill(bv, bv + bc_system_.nonZeros(), 0.0);
    size_t k = 0;
    for (int col = 0; col < scalar_pattern_.outerSize(); ++col)
      for (SpMat::InnerIterator it(scalar_pattern_, col); it; ++it, ++k) {
        const double m = alpha_c_ * ltl_values_[k] + options_.alpha_e * edge_values_[k];
        bv[bb_slot_[k]] += m;
        if (cc_slot_[k] >= 0) {
          const double si = topo_.is_front(static_cast<int>(it.row())) ? 1.0 : -1.0;
          const double sj = topo_.is_front(static_cast<int>(it.col())) ? 1.0 : -1.0;
          bv[cc_slot_[k]] += si * sj * m;
        }
      }
    for (const auto& pc : constraints_) {
      const int v = pc.vertex;
      const int p = fold(v);
      bv[bb_diag_[static_cast<size_t>(p)]] += ap * beta_ * beta_;
      if (!topo_.is_seam(v)) {
        const int q = p - ns;
        const double s = topo_.is_front(v) ? 1.0 : -1.0;
        bv[cc_diag_[static_cast<size_t>(q)]] += ap * gamma_ * gamma_;
        if (bc_slot_[static_cast<size_t>(q)] >= 0) {
          bv[bc_slot_[static_cast<size_t>(q)]] += ap * beta_ * gamma_ * s;
          bv[cb_slot_[static_cast<size_t>(q)]] += ap * beta_ * gamma_ * s;
        }
      }
    }
  };
  system_dirty_ = false;
  // Only the constrained set changed since the factorisation (e.g. landmarks and the midline
  // join the outline's constraints): each added or removed constraint is one rank-one term.
  bool bc_filled = false;
  if (factors_reusable_) {
    fill_bc();
    bc_filled = true;
    if (update_factors()) {
      ++updates_;
      return;
    }
  }
  // The worker takes the smaller a system: preempted on a busy machine, it still tends to be
  // done before the (b, c) system here is.
  run_concurrently(
      options_.concurrency,
      [&] {
        if (!bc_filled) fill_bc();
        bc_solver_.factorize(bc_system_);
      },
      [&] { a_solver_.factorize(a_system_); });
  failed_ = failed_ || a_solver_.info() != Eigen::Success || bc_solver_.info() != Eigen::Success;
  ++factorizations_;
  count_constraints(factored_front_, factored_back_);
  rank_one_terms_ = 0;
  factors_reusable_ = !failed_;
}

void SymmetricFiberMeshSolver::count_constraints(std::vector<int>& front,
                                                 std::vector<int>& back) const {
  front.assign(static_cast<size_t>(num_ab_), 0);
  back.assign(static_cast<size_t>(num_ab_), 0);
  for (const auto& pc : constraints_)
    ++(topo_.is_back(pc.vertex) ? back : front)[static_cast<size_t>(fold(pc.vertex))];
}

bool SymmetricFiberMeshSolver::update_factors() {
  // A constraint at vertex v adds alpha_p e e^T to the a system and alpha_p u u^T to the (b, c)
  // system, u = beta e_b + gamma s e_c (s = +1 on the first side, -1 on the mirror side).
  std::vector<int> front, back;
  count_constraints(front, back);
  struct Term {
    int p;
    double side;
    double sigma;
  };
  std::vector<Term> terms;
  for (int p = 0; p < num_ab_; ++p) {
    const int df = front[static_cast<size_t>(p)] - factored_front_[static_cast<size_t>(p)];
    const int db = back[static_cast<size_t>(p)] - factored_back_[static_cast<size_t>(p)];
    for (int k = 0; k < std::abs(df); ++k) terms.push_back({p, 1.0, df > 0 ? 1.0 : -1.0});
    for (int k = 0; k < std::abs(db); ++k) terms.push_back({p, -1.0, db > 0 ? 1.0 : -1.0});
  }
  if (rank_one_terms_ + static_cast<int>(terms.size()) > kMaxRankOneTerms) return false;
  // Additions first: the intermediate matrices then stay positive definite.
  std::stable_partition(terms.begin(), terms.end(), [](const Term& t) { return t.sigma > 0; });
  const int ns = topo_.num_seam;
  const bool coupled = std::abs(gamma_) > 1e-12;
  for (const Term& t : terms)  // a coupling outside the pattern would need new fill
    if (t.p >= ns && coupled && !coupled_[static_cast<size_t>(t.p - ns)]) return false;
  // The a and (b, c) factors are modified independently, one on each thread (the worker takes
  // the smaller a factor).
  bool a_ok = true, bc_ok = true;
  run_concurrently(
      planar_ ? Concurrency::kSerial : options_.concurrency,
      [&] {
        if (planar_) return;  // b is solved with the a factors
        std::vector<std::pair<int, double>> ubc;
        for (const Term& t : terms) {
          const size_t p = static_cast<size_t>(t.p);
          ubc.assign(1, {b_index_[p], beta_});
          if (t.p >= ns && coupled)
            ubc.emplace_back(c_index_[p - static_cast<size_t>(ns)], gamma_ * t.side);
          if (!(bc_ok = bc_solver_.rank_one_update(ubc, options_.alpha_p * t.sigma))) return;
        }
      },
      [&] {
        std::vector<std::pair<int, double>> ua(1);
        for (const Term& t : terms) {
          ua[0] = {a_index_[static_cast<size_t>(t.p)], 1.0};
          if (!(a_ok = a_solver_.rank_one_update(ua, options_.alpha_p * t.sigma))) return;
        }
      });
  if (!a_ok || !bc_ok) return false;
  rank_one_terms_ += static_cast<int>(terms.size());
  factored_front_ = std::move(front);
  factored_back_ = std::move(back);
  return true;
}

}  // namespace cs
