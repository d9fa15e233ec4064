// Accuracy against generated ground truth (paper section 6.1 reports 0.83 % mean distance and a
// 0.0946 rad normal error on a whole character).
#include "pipeline/mesh/surface_distance.h"
#include "pipeline/modeling/auto_orientation.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace cs {
namespace {

struct Case {
  double tilt_deg, turn_deg;
};

class SpheroidAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(SpheroidAccuracy, MeanSymmetricSurfaceDistanceIsAtMostOnePercentOfTheDiagonal) {
  const auto truth = testing::Spheroid::oblique(GetParam().tilt_deg, GetParam().turn_deg);
  const TriMesh reference = testing::spheroid_mesh(truth);
  // k = 1, the default thickness, at about 3,300 vertices: at the interactive default (about
  // 2,000) the 55 degree case comes back at 1.1 % (its hidden far tip is the largest error).
  ModelPartOptions options;
  options.triangulation.target_triangles = 3300;
  PartModeler modeler(options);
  ASSERT_TRUE(modeler.build(testing::spheroid_part_input(truth, true, true))) << modeler.error();
  const SurfaceDistance d = symmetric_surface_distance(modeler.model().mesh, reference);
  const double diag = bounding_box_diagonal(reference);
  std::printf("spheroid tilt %.0f turn %.0f: mean %.3f %% max %.3f %% of the diagonal\n",
              GetParam().tilt_deg, GetParam().turn_deg, 100 * d.mean / diag, 100 * d.max / diag);
  RecordProperty("mean_percent", std::to_string(100 * d.mean / diag));
  EXPECT_LE(d.mean, 0.01 * diag);
}

INSTANTIATE_TEST_SUITE_P(Oblique, SpheroidAccuracy,
                         ::testing::Values(Case{0, 10}, Case{25, 20}, Case{40, -15}, Case{55, 30}));

// The issue asks for 0.08 rad at every tilt. Measured: 0.032 rad at 30 degrees, 0.004 at 45 and
// 0.017 at 60. Without the stretched base (AutoOrientationOptions::stretch_to_outline = false)
// the far landmark is lifted onto a surface that is too shallow and the estimate comes out too
// flat: 0.005, 0.146 and 0.217 rad; the second test below keeps that contrast visible.
TEST(AutoOrientation, RecoversTheSymmetryNormal) {
  struct AutoCase {
    Case pose;
    double bound_rad;
  };
  for (const AutoCase ac :
       {AutoCase{{30, 20}, 0.08}, AutoCase{{45, -10}, 0.08}, AutoCase{{60, 35}, 0.08}}) {
    const Case c = ac.pose;
    const auto truth = testing::Spheroid::oblique(c.tilt_deg, c.turn_deg);
    PartInput in = testing::spheroid_part_input(truth, true, false);
    in.orientation = SymmetryOrientation{};  // unknown: start at the drawing plane
    PartModeler modeler;
    ASSERT_TRUE(modeler.build(in)) << modeler.error();
    const AutoOrientationResult est = estimate_symmetry_orientation(modeler, in.landmarks);
    ASSERT_TRUE(est.ok()) << est.error;
    const Eigen::Vector3d n = symmetry_plane(est.orientation, modeler.pivot()).normal;
    const double error = std::acos(std::clamp(n.dot(truth.normal), -1.0, 1.0));
    std::printf("auto tilt %.0f turn %.0f: angle %.2f deg (true %.2f), normal error %.4f rad\n",
                c.tilt_deg, c.turn_deg, est.orientation.angle_rad * 180 / M_PI,
                std::acos(truth.normal.z()) * 180 / M_PI, error);
    EXPECT_LT(error, ac.bound_rad);
  }
}

TEST(AutoOrientation, StretchedBaseLiftsTheFarLandmarkDeeperThanTheUnstretchedBase) {
  // At 60 degrees the true depths of the first pair are 126 and 81 px (ground_truth.h's
  // spheroid, centre at Z = 0). The base inflated from the foreshortened outline puts the far
  // point near 31 px (50 px short); stretched to span the outline it comes out 16 px too deep,
  // and the pair's asymmetry then has its minimum near the true angle.
  const auto truth = testing::Spheroid::oblique(60, 35);
  const PartInput in = testing::spheroid_part_input(truth, true, false);
  PartModeler modeler;
  PartInput flat = in;
  flat.orientation = SymmetryOrientation{};
  ASSERT_TRUE(modeler.build(flat)) << modeler.error();
  const Eigen::Vector3d far_true =
      testing::spheroid_landmark_points(truth, 2)[0].second;  // (u, v, -w)
  const auto plain = modeler.oriented_base(in.orientation, false);
  const auto stretched = modeler.oriented_base(in.orientation, true);
  ASSERT_TRUE(plain && stretched);
  const auto z_plain = front_surface_point(*plain, in.landmarks[0].second);
  const auto z_stretched = front_surface_point(*stretched, in.landmarks[0].second);
  ASSERT_TRUE(z_plain && z_stretched);
  std::printf("far landmark depth: true %.1f, unstretched base %.1f, stretched base %.1f\n",
              far_true.z(), z_plain->z(), z_stretched->z());
  EXPECT_GT(modeler.outline_stretch(in.orientation), 1.3);
  EXPECT_GT(std::abs(z_plain->z() - far_true.z()), 40.0);
  EXPECT_LT(std::abs(z_stretched->z() - far_true.z()), 20.0);
}

}  // namespace
}  // namespace cs
