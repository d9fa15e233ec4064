// The symmetric FiberMesh solver's reuse of its factorisations and its constraint enforcement.
#include "pipeline/modeling/fibermesh_solver.h"
#include "pipeline/modeling/model_part.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cs {
namespace {

double max_projection_error(const Eigen::MatrixX3d& V,
                            const std::vector<ProjectionConstraint>& constraints) {
  double err = 0;
  for (const auto& c : constraints)
    err =
        std::max(err, (V.row(c.vertex).head<2>().transpose() - c.target).lpNorm<Eigen::Infinity>());
  return err;
}

class SpheroidSolver : public ::testing::Test {
 protected:
  void SetUp() override {
    input = testing::spheroid_part_input(truth, true, true);
    ASSERT_TRUE(modeler.build(input)) << modeler.error();
  }
  testing::Spheroid truth = testing::Spheroid::oblique(40, 20);
  PartInput input;
  PartModeler modeler;
};

TEST_F(SpheroidSolver, ConjugateGradientMultiplierStepsMeetTheTolerance) {
  // The build's last solve runs multiplier steps until every projection is within 1e-3 px.
  const PartModel& m = modeler.model();
  EXPECT_LT(max_projection_error(m.mesh.V, m.active_constraints),
            FiberMeshOptions{}.multiplier_tolerance * 1.0001);
  // Without the extra steps the penalty alone leaves them far short: the steps do the work.
  SymmetricFiberMeshSolver solver(modeler.topology(), FiberMeshOptions{});
  solver.set_reference_shape(m.mesh.V);
  solver.set_plane(m.plane);
  solver.set_constraints(m.active_constraints);
  const Eigen::MatrixX3d plain = solver.solve(m.mesh.V, 1, 0);
  EXPECT_GT(max_projection_error(plain, m.active_constraints), 0.05);
  const Eigen::MatrixX3d exact = solver.solve(m.mesh.V, 1, 20);
  EXPECT_LT(max_projection_error(exact, m.active_constraints), 1.0001e-3);
}

TEST_F(SpheroidSolver, BuildAndRotationAnalyseTheCoupledPatternOnceForFitAndRefinement) {
  // The base shape in the drawing plane needs no coupled system (b is solved with the a
  // system's factors); one analysis for the fit that also covers the landmark vertices chosen
  // afterwards: the refinement reuses it, and its factors too (rank-one terms for the landmark
  // and midline constraints). Two factorisations and one update.
  EXPECT_EQ(modeler.analysis_count(), 1);
  EXPECT_EQ(modeler.factorization_count(), 2);
  EXPECT_EQ(modeler.update_count(), 1);
  SymmetryOrientation o = input.orientation;
  double step = 2 * M_PI / 180;
  for (int i = 0; i < 4; ++i, step = -step) {
    o.angle_rad += step;
    const int analyses = modeler.analysis_count(), factorizations = modeler.factorization_count();
    ASSERT_TRUE(modeler.set_orientation(o)) << modeler.error();
    EXPECT_EQ(modeler.factorization_count(), factorizations + 1);
    EXPECT_EQ(modeler.analysis_count(), analyses + 1);
  }
  const PartModel& m = modeler.model();
  EXPECT_LT(max_projection_error(m.mesh.V, m.active_constraints), 1.0001e-3);
}

TEST_F(SpheroidSolver, ReservedCouplingGivesTheSameShapeAsAFreshPattern) {
  // A superset pattern only adds structural zeros: the solution must not change.
  const PartModel& m = modeler.model();
  auto solve_with = [&](bool reserve) {
    SymmetricFiberMeshSolver solver(modeler.topology(), FiberMeshOptions{});
    solver.set_reference_shape(m.mesh.V);
    solver.set_plane(m.plane);
    if (reserve) {
      std::vector<int> all(static_cast<size_t>(modeler.topology().num_vertices()));
      for (size_t v = 0; v < all.size(); v += 3) all[v] = static_cast<int>(v);
      solver.reserve_coupling(all);
    }
    solver.set_constraints(m.active_constraints);
    return solver.solve(m.mesh.V, 2, 20);
  };
  const Eigen::MatrixX3d fresh = solve_with(false), reserved = solve_with(true);
  EXPECT_LT((fresh - reserved).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(SpheroidSolver, RankOneUpdatedFactorsSolveLikeAFreshFactorisation) {
  // Fit to the outline, then add the landmark and midline constraints: the updated factors must
  // give the shape that a solver factorising the refined system from scratch gives.
  const PartModel& m = modeler.model();
  const int weight = static_cast<int>(m.silhouette_constraints.size());
  SymmetricFiberMeshSolver updated(modeler.topology(), FiberMeshOptions{});
  updated.set_reference_shape(m.mesh.V);
  updated.set_plane(m.plane);
  std::vector<int> reserve;
  for (const auto& c : m.active_constraints) reserve.push_back(c.vertex);
  updated.reserve_coupling(reserve);
  updated.set_constraints(m.silhouette_constraints, weight);
  updated.solve(m.mesh.V, 1, 0);
  ASSERT_EQ(updated.factorization_count(), 1);
  updated.set_constraints(m.active_constraints, weight);
  const Eigen::MatrixX3d a = updated.solve(m.mesh.V, 2, 20);
  EXPECT_EQ(updated.factorization_count(), 1);
  EXPECT_EQ(updated.update_count(), 1);
  // ... and back to the outline alone (rank-one downdates).
  updated.set_constraints(m.silhouette_constraints, weight);
  const Eigen::MatrixX3d a_back = updated.solve(m.mesh.V, 2, 20);
  EXPECT_EQ(updated.factorization_count(), 1);
  EXPECT_EQ(updated.update_count(), 2);

  auto fresh = [&](const std::vector<ProjectionConstraint>& c) {
    SymmetricFiberMeshSolver solver(modeler.topology(), FiberMeshOptions{});
    solver.set_reference_shape(m.mesh.V);
    solver.set_plane(m.plane);
    solver.reserve_coupling(reserve);
    solver.set_constraints(c, weight);
    return solver.solve(m.mesh.V, 2, 20);
  };
  EXPECT_LT((a - fresh(m.active_constraints)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((a_back - fresh(m.silhouette_constraints)).cwiseAbs().maxCoeff(), 1e-6);
  // The refinement changes the shape by far more than that: the test can tell them apart.
  EXPECT_GT((a - a_back).cwiseAbs().maxCoeff(), 0.5);
}

}  // namespace
}  // namespace cs
