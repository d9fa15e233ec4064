// Accuracy of the whole build against a generated ground-truth creature (issue #3): the mean
// symmetric surface distance at most 1 % of the bounding-box diagonal and the maximum at most 6 %
// (the paper reports 0.83 % and 5.6 %).
#include "pipeline/assemble_creature.h"
#include "pipeline/assembly/position_parts.h"
#include "pipeline/build_creature.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/mesh/surface_distance.h"
#include "tests/pipeline/assembly/ground_truth_creature.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

namespace cs {
namespace {

struct View {
  double yaw_deg, pitch_deg;
};

class CreatureAccuracy : public ::testing::TestWithParam<View> {};

TEST_P(CreatureAccuracy, BuiltSolidIsWithinOnePercentMeanAndSixPercentMaxOfTheTruth) {
  testing::CreatureOptions view;
  view.yaw_deg = GetParam().yaw_deg;
  view.pitch_deg = GetParam().pitch_deg;
  const testing::GroundTruthCreature truth = testing::ground_truth_creature(view);
  ASSERT_TRUE(truth.ok()) << truth.error;
  cv::imwrite(std::string(CS_BINARY_DIR) + "/creature_accuracy_drawing_yaw" +
                  std::to_string(static_cast<int>(view.yaw_deg)) + ".png",
              truth.drawing);
  const TriMesh reference = testing::ground_truth_solid(truth);
  ASSERT_GT(reference.F.rows(), 0) << "union of the true parts failed";
  const MeshChecks truth_checks = check_mesh(reference, {false});
  ASSERT_TRUE(truth_checks.closed);
  ASSERT_EQ(truth_checks.components, 1);

  const CreatureBuild built = build_creature(truth.annotations);
  ASSERT_TRUE(built.ok()) << built.failed_stage << ": " << built.error;
  ASSERT_EQ(built.placements.size(), truth.parts.size());
  // The build places every part by the rule the ground truth was posed with.
  for (size_t i = 0; i < truth.parts.size(); ++i) {
    std::printf("%-15s truth: %-20s build: %-20s dz %.1f\n", truth.parts[i].name.c_str(),
                to_string(truth.parts[i].rule), to_string(built.placements[i].rule),
                built.placements[i].dz);
    EXPECT_EQ(built.placements[i].rule, truth.parts[i].rule) << truth.parts[i].name;
  }

  long part_vertices = 0;
  for (const auto& p : built.parts) part_vertices += static_cast<long>(p.mesh.V.rows());
  std::printf("parts: %ld vertices in all\n", part_vertices);
  const AssembledCreature assembled = assemble_creature(truth.annotations, truth.drawing, built);
  ASSERT_TRUE(assembled.ok()) << assembled.error;
  const TriMesh& mesh = assembled.textured.mesh;
  // One closed solid that a printer can take.
  const MeshChecks checks = check_mesh(mesh);
  EXPECT_TRUE(checks.closed);
  EXPECT_TRUE(checks.manifold);
  EXPECT_TRUE(checks.consistently_oriented);
  EXPECT_EQ(checks.self_intersections, 0);
  EXPECT_EQ(checks.components, 1);
  EXPECT_GT(checks.volume, 0.0);

  const SurfaceDistance d = symmetric_surface_distance(mesh, reference);
  const double diag = bounding_box_diagonal(reference);
  std::printf(
      "creature yaw %.0f pitch %.0f: %d vertices, mean %.3f %% max %.3f %% of the diagonal (%.1f "
      "px)\n",
      view.yaw_deg, view.pitch_deg, checks.vertices, 100 * d.mean / diag, 100 * d.max / diag, diag);
  RecordProperty("mean_percent", std::to_string(100 * d.mean / diag));
  RecordProperty("max_percent", std::to_string(100 * d.max / diag));
  EXPECT_LE(d.mean, 0.01 * diag);
  EXPECT_LE(d.max, 0.06 * diag);
  // The volumes agree too (a part at the wrong depth would change the union's volume).
  EXPECT_NEAR(checks.volume, truth_checks.volume, 0.05 * truth_checks.volume);
}

// Seen turned away (head behind the body, as in the paper's oblique views) and turned toward
// the viewer.
INSTANTIATE_TEST_SUITE_P(Oblique, CreatureAccuracy, ::testing::Values(View{40, 20}, View{-35, 15}));

// The bounds can fail: the same creature with one far leg pushed 80 px toward the viewer (a user's
// depth_offset the truth does not have) is more than 6 % of the diagonal off somewhere.
TEST(CreatureAccuracyControl, AMisplacedLegExceedsTheMaximumBound) {
  testing::GroundTruthCreature truth = testing::ground_truth_creature();
  ASSERT_TRUE(truth.ok()) << truth.error;
  const TriMesh reference = testing::ground_truth_solid(truth);
  ASSERT_GT(reference.F.rows(), 0);
  truth.annotations.parts[3].depth_offset = 80;  // leg_front_far
  const CreatureBuild built = build_creature(truth.annotations);
  ASSERT_TRUE(built.ok()) << built.error;
  std::vector<PartSurface> surfaces;
  for (const auto& p : built.parts) {
    PartSurface s;
    s.name = p.name;
    s.mesh = p.mesh;
    s.coords = p.mesh.V.leftCols<2>();
    surfaces.push_back(std::move(s));
  }
  const UnionResult u = union_parts(surfaces);
  ASSERT_TRUE(u.ok()) << u.error;
  const SurfaceDistance d = symmetric_surface_distance(u.mesh, reference);
  const double diag = bounding_box_diagonal(reference);
  std::printf("leg 80 px off: mean %.3f %% max %.3f %% of the diagonal\n", 100 * d.mean / diag,
              100 * d.max / diag);
  EXPECT_GT(d.max, 0.06 * diag);
}

}  // namespace
}  // namespace cs
