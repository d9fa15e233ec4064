#include "pipeline/assembly/disc_parameterization.h"
#include "pipeline/assembly/inner_distance_shape_context.h"
#include "pipeline/modeling/triangulate_outline.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>

namespace cs {
namespace {

// A U: two 20 x 100 arms joined by a 100 x 20 base; the arms' tips are 60 apart across the gap.
std::vector<Eigen::Vector2d> u_shape() {
  return {{0, 0}, {100, 0}, {100, 100}, {80, 100}, {80, 20}, {20, 20}, {20, 100}, {0, 100}};
}

TEST(InnerDistance, GoesAroundTheGapOfAU) {
  const auto poly = u_shape();
  const InnerDistances d = inner_distances(poly);
  // Tip (80, 100) to tip (20, 100): down to (80, 20), across to (20, 20), up: 80 + 60 + 80.
  EXPECT_NEAR(d.distance(3, 6), 220.0, 1e-9);
  EXPECT_EQ(d.next(3, 6), 4);
  // (0, 0) to (100, 100): the diagonal crosses the gap, so the path bends at (80, 20).
  EXPECT_NEAR(d.distance(0, 2), std::hypot(80, 20) + std::hypot(20, 80), 1e-9);
  EXPECT_NEAR(d.distance(0, 1), 100.0, 1e-12);
  EXPECT_TRUE((d.distance - d.distance.transpose()).cwiseAbs().maxCoeff() < 1e-9);
}

TEST(InnerDistanceShapeContext, IsInvariantToRotationScaleAndTranslation) {
  std::vector<Eigen::Vector2d> a, b;
  for (int i = 0; i < 60; ++i) {
    const double t = 2 * M_PI * i / 60;
    const Eigen::Vector2d p(std::cos(t) * (1.5 + 0.5 * std::cos(3 * t)),
                            std::sin(t) * (1.5 + 0.5 * std::cos(3 * t)));
    a.push_back(100 * p);
    b.push_back(37 * (Eigen::Rotation2Dd(2.0) * p) + Eigen::Vector2d(500, -20));
  }
  const Eigen::MatrixXd ha = inner_distance_shape_contexts(a, inner_distances(a));
  const Eigen::MatrixXd hb = inner_distance_shape_contexts(b, inner_distances(b));
  EXPECT_NEAR(ha.row(7).sum(), 1.0, 1e-12);
  const Eigen::MatrixXd cost = chi_square_costs(ha, hb);
  EXPECT_LT(cost.diagonal().maxCoeff(), 1e-9);
  // The three lobes are alike, so a point matches its counterparts a third of a turn away, but a
  // lobe tip does not match a waist.
  EXPECT_LT(cost(0, 20), 0.05);
  EXPECT_GT(cost(0, 10), 0.2);
}

TEST(CyclicMatch, FollowsAShiftedCopyAndHonoursAnchors) {
  const int n = 40;
  // Descriptors of b are those of a shifted by 3: cost zero on that diagonal.
  Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(n, n);
  for (int i = 0; i < n; ++i) cost(i, (i + 3) % n) = 0;
  const CyclicMatch m = match_cyclic_sequences(cost, {{0, 0}});
  ASSERT_TRUE(m.ok());
  int on_diagonal = 0;
  for (const auto& [i, j] : m.pairs) on_diagonal += j == (i + 3) % n;
  EXPECT_GE(on_diagonal, n - 4);
  EXPECT_EQ(m.pairs.front(), std::make_pair(0, 0));
  const CyclicMatch pinned = match_cyclic_sequences(cost, {{0, 0}, {20, 10}});
  ASSERT_TRUE(pinned.ok());
  EXPECT_NE(std::find(pinned.pairs.begin(), pinned.pairs.end(), std::make_pair(20, 10)),
            pinned.pairs.end());
  EXPECT_FALSE(match_cyclic_sequences(cost, {{0, 0}, {20, 10}, {25, 5}}).ok());
  EXPECT_FALSE(match_cyclic_sequences(cost, {{1, 0}}).ok());
}

TEST(OutlineSamples, StartAtTheJunctionCounterClockwise) {
  std::vector<Eigen::Vector2d> square{{0, 0}, {0, 100}, {100, 100}, {100, 0}};  // clockwise
  const OutlineSamples s = sample_closed_outline(square, {50, 120}, 8);
  ASSERT_EQ(s.points.size(), 8u);
  EXPECT_TRUE(s.reversed);
  EXPECT_NEAR(s.perimeter, 400, 1e-9);
  EXPECT_LT((s.points[0] - Eigen::Vector2d(50, 100)).norm(), 1e-9);
  EXPECT_LT((s.points[1] - Eigen::Vector2d(0, 100)).norm(), 1e-9);  // ccw: leftwards on top
  EXPECT_LT((s.points[2] - Eigen::Vector2d(0, 50)).norm(), 1e-9);
  EXPECT_NEAR(s.arc[4], 0.5, 1e-12);
}

class FlatDisc : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<Eigen::Vector2d> star;
    for (int i = 0; i < 120; ++i) {
      const double t = 2 * M_PI * i / 120;
      const double r = 100 * (1 + 0.35 * std::cos(5 * t));  // non-convex: a 5-armed star
      star.emplace_back(r * std::cos(t), r * std::sin(t));
    }
    TriangulateOutlineOptions options;
    options.target_triangles = 800;
    tri = triangulate_outline(star, options);
    ASSERT_TRUE(tri.ok()) << tri.error;
    V = Eigen::MatrixX3d::Zero(tri.V.rows(), 3);
    V.leftCols(2) = tri.V;
  }
  OutlineTriangulation tri;
  Eigen::MatrixX3d V;
};

TEST_F(FlatDisc, MeanValueMapHasTheBoundaryOnTheCircleAndNoFlips) {
  const DiscParameterization param(V, tri.F, tri.boundary);
  ASSERT_EQ(param.error(), "");
  const std::vector<double> angles = arc_length_angles(V, tri.boundary);
  const DiscMap map = param.map(angles);
  ASSERT_TRUE(map.ok()) << map.error;
  EXPECT_EQ(map.flipped_triangles, 0);
  for (size_t k = 0; k < tri.boundary.size(); ++k) {
    EXPECT_NEAR(map.uv.row(tri.boundary[k]).norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::atan2(map.uv(tri.boundary[k], 1), map.uv(tri.boundary[k], 0)),
                std::remainder(angles[k], 2 * M_PI), 1e-9);
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) EXPECT_LE(map.uv.row(v).norm(), 1.0 + 1e-12);

  // A strongly uneven but monotone boundary still gives no flipped triangle.
  std::vector<double> squeezed(angles.size());
  for (size_t k = 0; k < angles.size(); ++k)
    squeezed[k] = angles[k] + 0.9 * std::sin(angles[k]);  // derivative 1 + 0.9 cos > 0
  const DiscMap uneven = param.map(squeezed);
  ASSERT_TRUE(uneven.ok()) << uneven.error;
  EXPECT_EQ(uneven.flipped_triangles, 0);
}

TEST_F(FlatDisc, FlipsAreCountedAndBadBoundariesRefused) {
  const DiscParameterization param(V, tri.F, tri.boundary);
  DiscMap map = param.map(arc_length_angles(V, tri.boundary));
  ASSERT_TRUE(map.ok());
  Eigen::MatrixX2d mirrored = map.uv;
  mirrored.col(0) *= -1;
  EXPECT_EQ(count_flipped_triangles(mirrored, tri.F), tri.F.rows());
  std::vector<double> backwards = arc_length_angles(V, tri.boundary);
  std::swap(backwards[3], backwards[4]);
  EXPECT_FALSE(param.map(backwards).ok());
  EXPECT_FALSE(param.map({0.0, 1.0}).ok());
  // Two copies of the disc are not a disc.
  Eigen::MatrixX3i two(2 * tri.F.rows(), 3);
  Eigen::MatrixX3d V2(2 * V.rows(), 3);
  V2 << V, V;
  two << tri.F, tri.F.array() + static_cast<int>(V.rows());
  EXPECT_NE(DiscParameterization(V2, two, tri.boundary).error(), "");
}

}  // namespace
}  // namespace cs
