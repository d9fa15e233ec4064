#include "pipeline/modeling/model_part.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/modeling/concurrent_pair.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace cs {
namespace {

using testing::distance_to_polygon;

std::vector<Eigen::Vector2d> circle(double cx, double cy, double r, int n = 200) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i)
    p.emplace_back(cx + r * std::cos(2 * M_PI * i / n), cy + r * std::sin(2 * M_PI * i / n));
  return p;
}

std::vector<Eigen::Vector2d> bean(int n = 300) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    p.emplace_back(300 + 160 * std::cos(t), 200 + 70 * std::sin(t) + 25 * std::cos(2 * t));
  }
  return p;
}

bool is_active(const PartModel& m, const ProjectionConstraint& c) {
  return std::any_of(m.active_constraints.begin(), m.active_constraints.end(), [&](const auto& a) {
    return a.vertex == c.vertex && (a.target - c.target).norm() < 1e-9;
  });
}

double max_mirror_error(const PartModel& m, const SymmetricPartMesh& topo) {
  double err = 0;
  for (int v = 0; v < topo.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.mesh.V.row(v),
                          q = m.mesh.V.row(topo.mirror[static_cast<size_t>(v)]);
    err = std::max(err, (m.plane.reflect(p) - q).norm());
  }
  return err;
}

class ObliqueSpheroid : public ::testing::Test {
 protected:
  void SetUp() override {
    input = testing::spheroid_part_input(truth, true, true);
    ASSERT_TRUE(modeler.build(input)) << modeler.error();
  }
  testing::Spheroid truth = testing::Spheroid::oblique(40, 20);
  PartInput input;
  PartModeler modeler;
};

TEST_F(ObliqueSpheroid, SymmetricPairsAreMirrorImagesAndTheSymmetryCurveLiesInThePlane) {
  const PartModel& m = modeler.model();
  EXPECT_LT(max_mirror_error(m, modeler.topology()), 1e-3);
  for (int s = 0; s < modeler.topology().num_seam; ++s)
    EXPECT_LT(std::abs(m.plane.signed_distance(m.mesh.V.row(s).transpose())), 1e-3);
  EXPECT_NEAR(m.plane.normal.dot(truth.normal), 1.0, 1e-9);
}

TEST_F(ObliqueSpheroid, ConstrainedSilhouetteVerticesProjectOntoTheOutline) {
  const PartModel& m = modeler.model();
  ASSERT_GT(m.silhouette_constraints.size(), 50u);
  int active = 0;
  for (const auto& c : m.silhouette_constraints) {
    if (!is_active(m, c)) continue;  // overridden by a landmark or midline, or by its mirror twin
    ++active;
    EXPECT_LT(distance_to_polygon(input.outline, m.mesh.V.row(c.vertex).head<2>().transpose()), 0.5)
        << "vertex " << c.vertex;
  }
  EXPECT_GT(active, 0.9 * static_cast<double>(m.silhouette_constraints.size()));
}

TEST_F(ObliqueSpheroid, LandmarkAndMidlineVerticesProjectOntoTheirTargets) {
  const PartModel& m = modeler.model();
  ASSERT_EQ(m.landmark_vertices.size(), input.landmarks.size());
  for (size_t i = 0; i < input.landmarks.size(); ++i) {
    const auto [a, b] = m.landmark_vertices[i];
    EXPECT_LT((m.mesh.V.row(a).head<2>().transpose() - input.landmarks[i].first).norm(), 1.0);
    EXPECT_LT((m.mesh.V.row(b).head<2>().transpose() - input.landmarks[i].second).norm(), 1.0);
  }
  ASSERT_GT(m.midline_constraints.size(), 5u);
  std::vector<Eigen::Vector2d> open_midline = input.midline;
  for (const auto& c : m.midline_constraints) {
    double best = 1e9;  // distance to the open polyline
    for (size_t i = 0; i + 1 < open_midline.size(); ++i)
      best = std::min(best, distance_to_polygon({open_midline[i], open_midline[i + 1]},
                                                m.mesh.V.row(c.vertex).head<2>().transpose()));
    EXPECT_LT(best, 1.0);
    EXPECT_TRUE(modeler.topology().is_seam(c.vertex));
  }
}

TEST_F(ObliqueSpheroid, IsAClosedManifoldSolidWithoutSelfIntersections) {
  const MeshChecks c = check_mesh(modeler.model().mesh);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.volume, 0);
}

TEST_F(ObliqueSpheroid, MovingTargetsReusesTheFactorisationAndRotatingRefactorisesOnce) {
  const int before = modeler.factorization_count();
  auto moved = input.landmarks;
  moved[0].first += Eigen::Vector2d(2, -1);
  moved[0].second += Eigen::Vector2d(2, -1);
  ASSERT_TRUE(modeler.move_landmarks(moved));
  EXPECT_EQ(modeler.factorization_count(), before);
  auto midline = input.midline;
  for (size_t i = 1; i + 1 < midline.size(); ++i) midline[i].x() += 3;
  ASSERT_TRUE(modeler.move_midline(midline));
  EXPECT_EQ(modeler.factorization_count(), before);
  const PartModel& m = modeler.model();
  const auto [a, b] = m.landmark_vertices[0];
  EXPECT_LT((m.mesh.V.row(a).head<2>().transpose() - moved[0].first).norm(), 1.0);
  EXPECT_LT(max_mirror_error(m, modeler.topology()), 1e-3);

  SymmetryOrientation o = input.orientation;
  o.angle_rad += 5 * M_PI / 180;
  ASSERT_TRUE(modeler.set_orientation(o));
  // One factorisation to fit the rotated shape to the outline; landmarks and midline then join
  // the factors as rank-one terms.
  EXPECT_EQ(modeler.factorization_count(), before + 1);
  EXPECT_LT(max_mirror_error(modeler.model(), modeler.topology()), 1e-3);
}

// The second thread (inflation beside the solver's set-up, the two factorisations side by side)
// changes when work is done, not what is computed: one thread gives the same shape bit for bit.
TEST_F(ObliqueSpheroid, OneThreadGivesTheSameShape) {
  ModelPartOptions one_thread, two_threads;
  one_thread.fibermesh.concurrency = Concurrency::kSerial;
  two_threads.fibermesh.concurrency = Concurrency::kAlways;  // whatever the machine's load
  PartModeler serial(one_thread), parallel(two_threads);
  ASSERT_TRUE(serial.build(input)) << serial.error();
  ASSERT_TRUE(parallel.build(input)) << parallel.error();
  ASSERT_EQ(serial.model().mesh.V.rows(), parallel.model().mesh.V.rows());
  EXPECT_EQ((serial.model().mesh.V - parallel.model().mesh.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(serial.factorization_count(), parallel.factorization_count());
  EXPECT_EQ(serial.update_count(), parallel.update_count());
  // Rotating (a factorisation of both systems, then rank-one updates of both) as well.
  SymmetryOrientation o = input.orientation;
  o.angle_rad += 5 * M_PI / 180;
  ASSERT_TRUE(serial.set_orientation(o));
  ASSERT_TRUE(parallel.set_orientation(o));
  EXPECT_EQ((serial.model().mesh.V - parallel.model().mesh.V).cwiseAbs().maxCoeff(), 0.0);
}

TEST(RunConcurrently, RunsBothAndRethrowsEitherException) {
  for (Concurrency parallel : {Concurrency::kSerial, Concurrency::kAlways}) {
    int first = 0, second = 0;
    run_concurrently(
        parallel, [&] { first = 1; }, [&] { second = 2; });
    EXPECT_EQ(first + second, 3);
    EXPECT_THROW(run_concurrently(
                     parallel, [] {}, [] { throw std::runtime_error("second"); }),
                 std::runtime_error);
    EXPECT_THROW(run_concurrently(
                     parallel, [] { throw std::runtime_error("first"); }, [] {}),
                 std::runtime_error);
  }
}

TEST(ModelPart, CircleAtAngleZeroHasANearRoundCrossSection) {
  PartModeler modeler;
  PartInput in;
  in.outline = circle(300, 300, 100);
  ASSERT_TRUE(modeler.build(in)) << modeler.error();
  const auto& V = modeler.model().mesh.V;
  double rmin = 1e9, rmax = 0;
  int count = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    if (std::abs(V(i, 1) - 300) > 4) continue;  // the cross-section at the centre
    const double r = std::hypot(V(i, 0) - 300, V(i, 2));
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
    ++count;
  }
  ASSERT_GT(count, 20);
  EXPECT_GT(rmin / rmax, 0.9);
  EXPECT_GT(V.col(2).maxCoeff(), 90.0);  // close to the radius, 100
  EXPECT_NEAR(V.col(2).maxCoeff(), -V.col(2).minCoeff(), 1e-3);
}

// The touch UI's thickness slider runs k = 0.25 .. 4. A child must see the part get clearly
// thinner and fatter: depth (Z extent at angle 0) about proportional to sqrt(k), i.e. a factor 2
// per slider quarter; asserted as at least 1.6x between k = 0.25, 1 and 4 (1.4x is already
// plainly visible side by side, 1.6 leaves room below the design's 2x for the bulge the
// optimisation smooths away), with the outline and symmetry kept exactly.
TEST(ModelPart, ThicknessSliderScalesTheDepthAndKeepsTheOutline) {
  for (const auto& outline : {bean(), circle(200, 200, 60)}) {
    std::vector<double> depth;
    for (double k : {0.25, 1.0, 4.0}) {
      PartModeler modeler;
      PartInput in;
      in.outline = outline;
      in.thickness = k;
      ASSERT_TRUE(modeler.build(in)) << modeler.error();
      const PartModel& m = modeler.model();
      depth.push_back(m.mesh.V.col(2).maxCoeff() - m.mesh.V.col(2).minCoeff());
      EXPECT_LT(max_mirror_error(m, modeler.topology()), 1e-3) << "k = " << k;
      // The silhouette at angle 0 is the symmetry curve: every vertex projects inside or onto the
      // outline, and the curve's vertices onto it.
      for (int s = 0; s < modeler.topology().num_seam; ++s)
        EXPECT_LT(distance_to_polygon(outline, m.mesh.V.row(s).head<2>().transpose()), 0.5)
            << "k = " << k << ", seam vertex " << s;
      const MeshChecks c = check_mesh(m.mesh);
      EXPECT_TRUE(c.closed && c.manifold) << "k = " << k;
      EXPECT_EQ(c.self_intersections, 0) << "k = " << k;
      std::printf("k = %.2f: depth %.2f px\n", k, depth.back());
    }
    EXPECT_GT(depth[1], 1.6 * depth[0]) << depth[0] << " " << depth[1];
    EXPECT_GT(depth[2], 1.6 * depth[1]) << depth[1] << " " << depth[2];
  }
}

// Oblique, the slider changes the part's extent along the symmetry plane's normal (its
// thickness across the plane) the same way, and the fit keeps the silhouette on the outline.
TEST(ModelPart, ThicknessSliderActsOnAnObliquePartToo) {
  std::vector<double> width;
  for (double k : {0.25, 1.0, 4.0}) {
    PartModeler modeler;
    PartInput in;
    in.outline = circle(200, 200, 60);
    in.orientation.direction = Eigen::Vector2d(1, 0);
    in.orientation.angle_rad = 30 * M_PI / 180;
    in.thickness = k;
    ASSERT_TRUE(modeler.build(in)) << modeler.error();
    const PartModel& m = modeler.model();
    const Eigen::VectorXd across = m.mesh.V * m.plane.normal;
    width.push_back(across.maxCoeff() - across.minCoeff());
    EXPECT_LT(max_mirror_error(m, modeler.topology()), 1e-3) << "k = " << k;
    const MeshChecks c = check_mesh(m.mesh);
    EXPECT_TRUE(c.closed && c.manifold) << "k = " << k;
    EXPECT_EQ(c.self_intersections, 0) << "k = " << k;
    for (const auto& sc : m.silhouette_constraints) {
      if (!is_active(m, sc)) continue;
      EXPECT_LT(distance_to_polygon(in.outline, m.mesh.V.row(sc.vertex).head<2>().transpose()), 0.5)
          << "k = " << k;
    }
    std::printf("oblique k = %.2f: width across the plane %.2f px\n", k, width.back());
  }
  EXPECT_GT(width[1], 1.5 * width[0]) << width[0] << " " << width[1];
  EXPECT_GT(width[2], 1.5 * width[1]) << width[1] << " " << width[2];
}

TEST(ModelPart, NonConvexOutlineAtAnObliqueAngleIsAValidSolid) {
  // At 60 degrees this elongated outline is foreshortened so much that fitting the rotated base
  // shape folds its tip; the CLI then refuses the part (exit 1) rather than print it.
  for (double angle_deg : {0.0, 30.0, 45.0}) {
    PartModeler modeler;
    PartInput in;
    in.outline = bean();
    in.orientation.direction = Eigen::Vector2d(0.8, 0.6);
    in.orientation.angle_rad = angle_deg * M_PI / 180;
    ASSERT_TRUE(modeler.build(in)) << modeler.error();
    const MeshChecks c = check_mesh(modeler.model().mesh);
    EXPECT_TRUE(c.closed && c.manifold) << angle_deg;
    EXPECT_EQ(c.self_intersections, 0) << angle_deg;
    EXPECT_GT(c.volume, 0) << angle_deg;
    EXPECT_LT(max_mirror_error(modeler.model(), modeler.topology()), 1e-3) << angle_deg;
    for (const auto& sc : modeler.model().silhouette_constraints)
      if (is_active(modeler.model(), sc)) {
        EXPECT_LT(distance_to_polygon(in.outline,
                                      modeler.model().mesh.V.row(sc.vertex).head<2>().transpose()),
                  0.5);
      }
  }
}

TEST(ModelPart, RefusesAnOutlineThatCannotBeTriangulated) {
  PartModeler modeler;
  PartInput in;
  in.outline = {{0, 0}, {10, 0}, {20, 0}};
  EXPECT_FALSE(modeler.build(in));
  EXPECT_FALSE(modeler.error().empty());
}

}  // namespace
}  // namespace cs
