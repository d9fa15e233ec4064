#include "pipeline/modeling/silhouette_matching.h"
#include "pipeline/modeling/model_part.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <set>

namespace cs {
namespace {

// Arc-length position of the closest point of a closed polygon.
double outline_param(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = 1e300, param = 0, along = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()], ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d = (a + t * ab - p).norm();
    if (d < best) {
      best = d;
      param = along + t * ab.norm();
    }
    along += ab.norm();
  }
  return param;
}

TEST(SilhouetteMatching, IsOneToOneAndKeepsTheOrderOfTheOutline) {
  const auto truth = testing::Spheroid::oblique(50, -30);
  PartModeler modeler;
  PartInput in = testing::spheroid_part_input(truth, false, false);
  ASSERT_TRUE(modeler.build(in)) << modeler.error();
  // Match the outline against the base shape just after rotation (before any fitting).
  const auto rotated = modeler.oriented_base(in.orientation);
  ASSERT_TRUE(rotated);
  std::vector<Eigen::Vector2d> samples = resample_closed_polygon(in.outline, 6.0);
  const SilhouetteMatch match = match_outline_to_silhouette(*rotated, samples);
  ASSERT_TRUE(match.ok()) << match.error;
  ASSERT_EQ(match.vertices.size(), samples.size());
  EXPECT_EQ(std::set<int>(match.vertices.begin(), match.vertices.end()).size(), samples.size());
  // Order: the matched vertices' positions along the outline increase cyclically, with at most
  // one wrap-around.
  int wraps = 0;
  for (size_t k = 0; k < match.vertices.size(); ++k) {
    const auto p = [&](size_t i) {
      return outline_param(
          in.outline,
          rotated->V.row(match.vertices[i % match.vertices.size()]).head<2>().transpose());
    };
    if (p(k + 1) < p(k)) ++wraps;
  }
  EXPECT_LE(wraps, 1);
}

TEST(SilhouetteMatching, FailsCleanlyWithMoreSamplesThanSilhouetteVertices) {
  const auto truth = testing::Spheroid::oblique(30, 0);
  PartModeler modeler;
  PartInput in = testing::spheroid_part_input(truth, false, false);
  ASSERT_TRUE(modeler.build(in));
  const auto samples = resample_closed_polygon(in.outline, 0.05);
  EXPECT_FALSE(match_outline_to_silhouette(modeler.model().mesh, samples).ok());
}

}  // namespace
}  // namespace cs
