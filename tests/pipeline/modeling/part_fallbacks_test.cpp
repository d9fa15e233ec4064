// The fallback ladder (pipeline/modeling/part_fallbacks.h): every outline ends as a valid solid,
// and each repair that fired is named.
#include "pipeline/modeling/part_fallbacks.h"

#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cs {
namespace {

using Outline = std::vector<Eigen::Vector2d>;

// A curled tail: a tapering band along a shrinking arc, 290 degrees round.
Outline curl() {
  Outline outer, inner;
  for (int i = 0; i <= 60; ++i) {
    const double s = i / 60.0, t = s * 290.0 * M_PI / 180.0;
    const double r = 120.0 * (1.0 - 0.45 * s), w = 22.0 * (1.0 - 0.6 * s);
    outer.emplace_back(300 + (r + w) * std::cos(t), 300 + (r + w) * std::sin(t));
    inner.emplace_back(300 + (r - w) * std::cos(t), 300 + (r - w) * std::sin(t));
  }
  outer.insert(outer.end(), inner.rbegin(), inner.rend());
  return outer;
}

// A pointed ear: a narrow triangle, each edge traced with a few points.
Outline ear() {
  const Eigen::Vector2d a(200, 100), b(260, 110), c(215, 330);
  Outline out;
  for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
    for (int k = 0; k < 6; ++k) out.push_back(p + (q - p) * (k / 6.0));
  return out;
}

// A frontal figure with two stubby arms, as a whole silhouette.
Outline figure_with_arms() {
  Outline out;
  for (int i = 0; i < 160; ++i) {
    const double t = 2 * M_PI * i / 160;
    const double arms = 0.55 * std::exp(-std::pow(std::remainder(t, M_PI) / 0.18, 2));
    const double r = 1.0 + arms;
    out.emplace_back(300 + 110 * r * std::cos(t), 300 + 150 * std::sin(t) * (1.0 - 0.5 * arms));
  }
  return out;
}

PartInput input_for(const Outline& outline, double angle_deg) {
  PartInput in;
  in.outline = outline;
  in.orientation.direction = Eigen::Vector2d(1, 0);
  in.orientation.angle_rad = angle_deg * M_PI / 180.0;
  return in;
}

double max_mirror_error(const PartModeler& m) {
  double err = 0;
  const TriMesh& mesh = m.model().mesh;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Vector3d p = mesh.V.row(v), q = mesh.V.row(m.topology().mirror[size_t(v)]);
    err = std::max(err, (m.model().plane.reflect(p) - q).norm());
  }
  return err;
}

TEST(PartFallbacks, PlainInflationIsAValidMirrorSymmetricSolidOnTheOutline) {
  ModelPartOptions options;
  options.inflation_only = true;
  options.inflation.relaxation_iterations = 0;
  for (const Outline& outline : {curl(), ear(), figure_with_arms()}) {
    for (const double k : {0.05, 1.0, 20.0}) {
      PartInput in = input_for(outline, 60);  // the angle gives way: it is plain inflation
      in.thickness = k;
      PartModeler m(options);
      ASSERT_TRUE(m.build(in)) << m.error();
      EXPECT_TRUE(is_valid_solid(check_mesh(m.model().mesh))) << "k " << k;
      EXPECT_NEAR(m.model().plane.normal.z(), 1.0, 1e-12);
      EXPECT_LT(max_mirror_error(m), 1e-9);
      for (const ProjectionConstraint& c : m.model().silhouette_constraints) {
        const Eigen::Vector2d xy = m.model().mesh.V.row(c.vertex).head<2>();
        EXPECT_LT(testing::distance_to_polygon(outline, xy), 0.5);
      }
    }
  }
}

TEST(PartFallbacks, ASolidFirstBuildNeedsNone) {
  const PartInput in = testing::spheroid_part_input(testing::Spheroid::oblique(40, 20), true, true);
  PartModeler m;
  const bool built = m.build(in);
  const SolvedPart solved = solve_part_with_fallbacks(std::move(m), built, in, {});
  ASSERT_TRUE(solved.ok()) << solved.error;
  EXPECT_TRUE(solved.fallbacks.empty());
  EXPECT_FALSE(solved.input.midline.empty());
  EXPECT_FALSE(solved.input.landmarks.empty());
}

TEST(PartFallbacks, TheLadderStopsAtTheFirstStepThatGivesASolid) {
  const PartInput in = testing::spheroid_part_input(testing::Spheroid::oblique(40, 20), true, true);
  // As if the first build had failed: the first rung drops the midline, and that solves.
  const SolvedPart solved = solve_part_with_fallbacks(PartModeler(), false, in, {});
  ASSERT_TRUE(solved.ok()) << solved.error;
  ASSERT_EQ(solved.fallbacks.size(), 1u);
  EXPECT_EQ(solved.fallbacks[0].step, "midline ignored");
  EXPECT_TRUE(solved.fallbacks[0].weakens_annotation);
  EXPECT_TRUE(solved.input.midline.empty());
  EXPECT_FALSE(solved.input.landmarks.empty());
  EXPECT_TRUE(is_valid_solid(solved.checks));
}

// Thin, curled, pointed and frontal outlines at every angle up to the contract's 90 degrees: a
// valid solid always, and every repair that fired named, with whether an annotation gave way.
TEST(PartFallbacks, EveryOutlineAtEveryAngleEndsAsAValidSolid) {
  for (const Outline& outline : {curl(), ear(), figure_with_arms()}) {
    for (const double angle : {0.0, 45.0, 80.0, 90.0}) {
      const PartInput in = input_for(outline, angle);
      PartModeler m;
      const bool built = m.build(in);
      const SolvedPart solved = solve_part_with_fallbacks(std::move(m), built, in, {});
      ASSERT_TRUE(solved.ok()) << angle << ": " << solved.error;
      EXPECT_TRUE(is_valid_solid(solved.checks)) << angle;
      EXPECT_TRUE(is_valid_solid(check_mesh(solved.modeler.model().mesh))) << angle;
      for (const PartFallback& f : solved.fallbacks) EXPECT_FALSE(f.step.empty());
      const double kept = std::abs(solved.input.orientation.angle_rad) * 180.0 / M_PI;
      EXPECT_LE(kept, angle + 1e-9);
      const bool turned =
          std::any_of(solved.fallbacks.begin(), solved.fallbacks.end(), [](const PartFallback& f) {
            return f.step.rfind("plane turned", 0) == 0 || f.step.rfind("plain inflation", 0) == 0;
          });
      EXPECT_TRUE(turned || kept >= angle - 1e-9) << angle;  // a lower plane is always said
    }
  }
}

}  // namespace
}  // namespace cs
