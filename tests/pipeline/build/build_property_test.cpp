// Property (issue #12, contract cli.md): every valid annotation file builds into one closed,
// manifold solid without self-intersections; a shape never fails a build. Over random files
// (random_annotations.h), seeds 0 .. kCases - 1 here; scripts/property-test.sh runs the CLI over
// as many as asked.
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/print/make_printable.h"
#include "tests/pipeline/build/random_annotations.h"

#include <gtest/gtest.h>

namespace cs {
namespace {

constexpr int kCases = 24;

class BuildProperty : public ::testing::TestWithParam<int> {};

TEST_P(BuildProperty, EveryValidFileBuildsIntoOneCleanSolid) {
  cs::testing::SeededChoices choices(static_cast<std::uint64_t>(GetParam()));
  const Annotations annotations = cs::testing::random_annotations(choices);
  ASSERT_TRUE(parse_annotations(write_annotations(annotations)).ok());
  const cv::Mat drawing = cs::testing::random_drawing(annotations, choices);
  SCOPED_TRACE(write_annotations(annotations));

  const CreatureBuild built = build_creature(annotations);
  ASSERT_TRUE(built.ok()) << built.failed_stage << ": " << built.error;
  for (const PartResult& part : built.parts) {
    EXPECT_TRUE(is_valid_solid(part.checks)) << part.name;
    EXPECT_EQ(part.checks.components, 1) << part.name;
  }
  const AssembledCreature assembled = assemble_creature(annotations, drawing, built);
  ASSERT_TRUE(assembled.ok()) << assembled.error;
  const MeshChecks& c = assembled.checks;
  EXPECT_TRUE(c.closed && c.manifold && c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.volume, 0);

  std::vector<PrintablePart> parts;
  for (const PartAnnotation& p : annotations.parts) parts.push_back({p.name, p.parent});
  const PrintableToy toy = make_printable(assembled.textured, assembled.face_part, parts, {});
  EXPECT_TRUE(toy.ok()) << toy.error;
}

INSTANTIATE_TEST_SUITE_P(Seeds, BuildProperty, ::testing::Range(0, kCases));

}  // namespace
}  // namespace cs
