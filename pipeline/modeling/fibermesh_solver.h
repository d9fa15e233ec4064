// Paper 4.1, Eq. 1 and Eq. 2: FiberMesh-style shape optimisation with symmetry terms.
//
// A small stateful solver on a fixed SymmetricPartMesh connectivity. Each iteration solves
//   Eq. 1: smooth Laplacian magnitudes c and edge lengths e (graph Laplacian, factorised once),
//   Eq. 2: positions minimising alpha_c E_c + alpha_e E_e + alpha_p E_p,
// where E_s and E_m are enforced exactly by construction (their limit at infinite weight): the
// unknowns are one side's vertices (3 DOF each) and the symmetry-curve vertices inside the plane
// (2 DOF each); the other side is their mirror image. The Eq. 2 matrix depends only on the plane,
// on the thickness k and on which vertices carry projection constraints, so it is factorised
// once and reused while only targets change; its symbolic analysis is reused while the
// constrained (or reserved) vertices stay within the analysed pattern.
//
// E_c uses the graph Laplacian D - A with neighbour averages weighted by the cotangent weights of
// a reference shape (the initial inflation): the same scale as D - A, but without the tangential
// bias that uniform weights have on unevenly sampled surfaces, which made E_c deflate the part.
// Cotangent weights are invariant under rigid motions, so a rotated part keeps them.
// Projection constraints are met exactly in the limit by the method of multipliers (the residual
// is carried over as a target offset each iteration), with the paper's penalty weight.
//
// Frame: the drawing frame (pixels); the projection P drops Z.
#pragma once

#include "pipeline/core/plane.h"
#include "pipeline/modeling/concurrent_pair.h"
#include "pipeline/modeling/symmetric_mesh.h"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <utility>
#include <vector>

namespace cs {

struct FiberMeshOptions {
  int iterations = 5;       // alternations of Eq. 1 and Eq. 2 (paper: about 5)
  double alpha_e = 1.0;     // edge-length term
  double alpha_p = 1000.0;  // projection constraints
  double thickness = 1.0;   // k in alpha_c = k * #E / #B
  int multiplier_steps =
      20;  // at most this many extra constraint-residual steps in the last iteration
  // The extra steps stop once every constrained projection is this close to its target (pixels).
  double multiplier_tolerance = 1e-3;
  // Factorise (and update) the two Eq. 2 systems on two threads (and, in PartModeler, inflate the
  // base shape beside the solver's set-up); the results are the same either way.
  Concurrency concurrency = Concurrency::kWhenCoreIdle;
};

// Eigen's simplicial LDL^T factor that can also be modified by rank-one terms in place: the
// factor of A becomes that of A + sigma u u^T (Gill, Golub, Murray and Saunders' method C1, run
// only along the elimination-tree paths of u's entries, as in Davis and Hager 1999). Valid while
// the pattern of u u^T lies inside the analysed pattern, so no new fill appears. A few columns
// are touched instead of refactorising the whole matrix.
class UpdatableLDLT : public Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> {
 public:
  // u: (row, value) pairs in the matrix's own numbering. Returns false when a pivot would not be
  // positive; the factor is then unusable until the next factorize().
  bool rank_one_update(const std::vector<std::pair<int, double>>& u, double sigma);
  // Symbolic analysis of `a` (lower triangle used) with a given elimination order (order[k]: the
  // unknown eliminated k-th) instead of a fresh AMD ordering: for a matrix whose pattern is, or
  // lies inside, one already ordered.
  void analyze_with_order(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXi& order);
  // The analysed elimination order (empty before an analysis).
  const Eigen::VectorXi& elimination_order() const { return m_Pinv.indices(); }

 private:
  Eigen::VectorXd work_;
  std::vector<int> path_;
  std::vector<char> on_path_;
};

struct ProjectionConstraint {
  int vertex = -1;
  Eigen::Vector2d target;  // drawing frame (X, Y)
};

class SymmetricFiberMeshSolver {
 public:
  SymmetricFiberMeshSolver(const SymmetricPartMesh& topology, const FiberMeshOptions& options);

  // Changing the plane refactorises on the next solve.
  void set_plane(const Plane& plane);
  // Changing only the targets reuses the factorisation; changing the constrained vertex set
  // modifies it by one rank-one term per added or removed constraint (refactorising only when
  // the set changes wholesale or the pattern no longer covers it).
  // alpha_c = k #E / #B counts `weight_count` constraints (0: all of them): the modeller counts
  // the outline's, so that adding landmarks or a midline leaves the thickness term alone.
  void set_constraints(const std::vector<ProjectionConstraint>& constraints, int weight_count = 0);
  void set_thickness(double k);
  // Cotangent weights of E_c from `reference` (#V x 3). Until called, E_c uses D - A.
  void set_reference_shape(const Eigen::MatrixX3d& reference);
  // Vertices that may soon carry projection constraints (e.g. landmark candidates): their
  // in-plane/normal coupling is kept in the sparsity pattern, so that constraining them later
  // reuses the symbolic analysis. Cleared by set_plane.
  void reserve_coupling(const std::vector<int>& vertices);

  // Runs `iterations` alternations (default options.iterations) from `start` (#V x 3) and returns
  // the new positions, exactly symmetric about the plane.
  // `multiplier_steps` < 0 uses options.multiplier_steps; a warm start needs fewer.
  Eigen::MatrixX3d solve(const Eigen::MatrixX3d& start, int iterations = 0,
                         int multiplier_steps = -1);

  const Plane& plane() const { return plane_; }
  const std::vector<ProjectionConstraint>& constraints() const { return constraints_; }
  int factorization_count() const { return factorizations_; }
  // Constraint-set changes absorbed by rank-one modifications instead of a factorisation.
  int update_count() const { return updates_; }
  // Symbolic analyses (orderings) of the coupled system; a subset of the factorisations.
  int analysis_count() const { return analyses_; }
  bool failed() const { return failed_; }

 private:
  // Adds alpha_p P^T targets (one drawing-frame vector per constraint, relative to the plane's
  // origin) to the right-hand sides.
  void add_projection_terms(const std::vector<Eigen::Vector2d>& targets, Eigen::VectorXd& rhs_a,
                            Eigen::VectorXd& rhs_bc) const;
  // Drawing-frame projection of vertex v, relative to the origin, from the reduced unknowns.
  Eigen::Vector2d projection(int v, const Eigen::VectorXd& a, const Eigen::VectorXd& bc) const;
  int fold(int v) const {  // vertex -> its seam-or-first-side representative
    return v < num_ab_ ? v : v - topo_.num_side;
  }
  Eigen::VectorXd smooth_symmetric(const Eigen::VectorXd& values) const;  // Eq. 1 solve
  void rebuild_scalar_matrices();
  void rebuild_system();
  bool update_factors();
  void count_constraints(std::vector<int>& front, std::vector<int>& back)
      const;  // rank-one modifications from the factored constraint counts to now
  void build_a_pattern();
  void build_bc_pattern();
  void build_c_pattern();
  Eigen::VectorXd solve_bc(const Eigen::VectorXd& rhs) const;  // (b, c) unknowns

  const SymmetricPartMesh& topo_;
  FiberMeshOptions options_;
  Plane plane_;
  // Plane frame: e1 is horizontal (perpendicular to Z), so that a vertex's drawing-frame
  // projection is (a, beta * b + gamma * c) in the basis (e1_xy, f) of the drawing plane.
  Eigen::Vector3d e1_, e2_, origin_;
  Eigen::Vector2d e1_xy_, f_xy_;
  double beta_ = 1.0, gamma_ = 0.0;
  std::vector<ProjectionConstraint> constraints_;
  std::vector<Eigen::Vector2d> constraint_bias_;  // accumulated residuals (method of multipliers)

  Eigen::MatrixX2i edges_;
  // Eq. 1 on one side and the symmetry curve: c and e are mirror-symmetric, so the system is
  // folded onto seam + one side (I - D^-1 A, graph Laplacian).
  UpdatableLDLT eq1_solver_;
  Eigen::SparseMatrix<double> eq1_matrix_;       // its pattern is the a system's: one AMD ordering
  Eigen::SparseMatrix<double> shape_laplacian_;  // N x N, E_c
  Eigen::SparseMatrix<double> shape_laplacian_t_;  // its transpose
  Eigen::SparseMatrix<double> edge_laplacian_;     // N x N, D - A (normal matrix of E_e)
  Eigen::SparseMatrix<double> scalar_pattern_;     // union pattern of Lc^T Lc and D - A
  std::vector<double> ltl_values_, edge_values_;   // aligned with scalar_pattern_
  // In the plane frame the unknowns split into an in-plane coordinate a (symmetry-curve and
  // one-side vertices), and the pair (b, c): b like a, c (normal) for one-side vertices only.
  // E_c and E_e act on each coordinate alike; only E_p couples b and c, vertex by vertex.
  Eigen::SparseMatrix<double> a_system_, bc_system_;
  std::vector<int> a_slot_, bb_slot_, cc_slot_;  // per scalar_pattern_ entry (-1: none)
  std::vector<char> coupled_;   // per one-side vertex: b and c coupled in the pattern
  std::vector<char> reserved_;  // per one-side vertex: coupling kept for future constraints
  std::vector<int> a_diag_, bb_diag_, cc_diag_, bc_slot_, cb_slot_;  // per reduced index
  // Positions of each folded vertex's a, b and c in the two systems.
  std::vector<int> a_index_, b_index_, c_index_;
  UpdatableLDLT a_solver_, bc_solver_;
  // Drawing plane: b is solved with a_solver_ and c with c_solver_ instead of bc_solver_.
  Eigen::SparseMatrix<double> c_system_;
  std::vector<int> c_slot_;  // per scalar_pattern_ entry (-1: none)
  UpdatableLDLT c_solver_;
  bool planar_ = false;
  bool bc_pattern_built_ = false;
  bool c_pattern_built_ = false;
  // What the factors hold: constraints per folded vertex on the first side (the symmetry curve
  // counts here) and on the mirror side; valid while the rest of the matrix is unchanged.
  std::vector<int> factored_front_, factored_back_;
  bool factors_reusable_ = false;
  int rank_one_terms_ = 0;  // since the last factorisation (rounding builds up)
  int weight_count_ = 0;
  int num_ab_ = 0;  // seam + one side
  int num_c_ = 0;   // one side
  bool patterns_built_ = false;
  bool system_dirty_ = true;
  bool failed_ = false;
  int factorizations_ = 0;
  int analyses_ = 0;
  int updates_ = 0;
  double alpha_c_ = 0;
};

}  // namespace cs
