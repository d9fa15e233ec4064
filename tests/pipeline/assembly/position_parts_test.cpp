// Central and biased positioning (paper 5.2) on generated parts with known depths.
#include "pipeline/assembly/position_parts.h"

#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

namespace cs {
namespace {

using testing::Spheroid;

constexpr int kWidth = 700, kHeight = 500;

Spheroid spheroid(Eigen::Vector3d centre, double a, double b, Eigen::Vector3d axis) {
  Spheroid s;
  s.center = centre;
  s.long_semi_axis = a;
  s.short_semi_axis = b;
  s.long_axis = axis.normalized();
  s.normal = Eigen::Vector3d::UnitZ();
  return s;
}

// A part modelled with its symmetry plane Z = centre.z (a drawing-plane part), and its outline.
void add_part(const std::string& name, const Spheroid& s, int parent, int twin, Annotations& ann,
              std::vector<PartResult>& parts) {
  PartAnnotation a;
  a.name = name;
  for (const auto& p : testing::spheroid_outline(s, 120))
    a.outline.emplace_back(p.x(), kHeight - p.y());
  a.parent = parent;
  a.twin = twin;
  ann.parts.push_back(a);
  PartResult r;
  r.name = name;
  r.mesh = testing::spheroid_mesh(s, 32, 64);
  r.plane.normal = Eigen::Vector3d::UnitZ();
  r.plane.offset = -s.center.z();
  r.pivot = s.center;
  parts.push_back(r);
}

Annotations empty_annotations() {
  Annotations ann;
  ann.width = kWidth;
  ann.height = kHeight;
  return ann;
}

TEST(PositionParts, CentralPutsADetachedPartAtTheParentsMeanDepth) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("head", spheroid({450, 300, 300}, 60, 50, {1, 0, 0}), 0, -1, ann, parts);
  ann.parts[1].depth_offset = 5;
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  ASSERT_EQ(placed.size(), 2u);
  EXPECT_EQ(placed[0].rule, PartPlacement::Rule::kRoot);
  EXPECT_EQ(placed[0].dz, 0.0);
  ASSERT_EQ(placed[1].rule, PartPlacement::Rule::kCentral);
  ASSERT_TRUE(placed[1].anchor);
  // The body is symmetric about Z = 0, so the mean of its two crossings is 0 (up to the
  // polygonal surface).
  EXPECT_NEAR(placed[1].anchor->z(), 0.0, 1e-6);
  EXPECT_NEAR(placed[1].dz, -300.0 + 5.0, 1e-6);
  EXPECT_NEAR(parts[1].plane.signed_distance(*placed[1].anchor), -5.0, 1e-6);  // 5 px in front
  EXPECT_NEAR(parts[1].mesh.V.col(2).mean(), 5.0, 1e-6);
  EXPECT_NEAR(parts[1].pivot.z(), 5.0, 1e-9);
}

TEST(PositionParts, IntersectingPartStays) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("head", spheroid({450, 300, 20}, 60, 50, {1, 0, 0}), 0, -1, ann, parts);
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  EXPECT_EQ(placed[1].rule, PartPlacement::Rule::kIntersecting);
  EXPECT_EQ(placed[1].dz, 0.0);
  EXPECT_NEAR(parts[1].pivot.z(), 20.0, 1e-12);
}

TEST(PositionParts, BiasedPutsTwinsOnOppositeSidesOfTheParentsPlane) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("leg_near", spheroid({240, 160, 0}, 60, 20, {0, 1, 0}), 0, -1, ann, parts);
  add_part("leg_far", spheroid({265, 160, 0}, 60, 20, {0, 1, 0}), 0, 1, ann, parts);
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  ASSERT_EQ(placed[1].rule, PartPlacement::Rule::kBiasedNear);
  ASSERT_EQ(placed[2].rule, PartPlacement::Rule::kBiasedFar);
  for (int i : {1, 2}) {
    const Eigen::Vector3d anchor = *placed[static_cast<size_t>(i)].anchor;
    // The anchor is on the body's surface, and the leg's plane passes through it.
    const auto depths = surface_depths_along_z(parts[0].mesh, anchor.head<2>());
    ASSERT_EQ(depths.size(), 2u);
    EXPECT_NEAR(anchor.z(), i == 1 ? depths.front() : depths.back(), 1e-9);
    EXPECT_NEAR(parts[static_cast<size_t>(i)].plane.signed_distance(anchor), 0.0, 1e-9);
  }
  EXPECT_GT(placed[1].anchor->z(), 20.0);   // the near leg in front of the body's plane
  EXPECT_LT(placed[2].anchor->z(), -20.0);  // the far leg behind it
}

TEST(PositionParts, SurfaceDepthsCountAVertexCrossingOnce) {
  // A regular octahedron: the line through its top and bottom vertices crosses it twice.
  TriMesh m;
  m.V.resize(6, 3);
  m.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  const auto depths = surface_depths_along_z(m, {0, 0});
  ASSERT_EQ(depths.size(), 2u);
  EXPECT_DOUBLE_EQ(depths[0], 1.0);
  EXPECT_DOUBLE_EQ(depths[1], -1.0);
  EXPECT_TRUE(surface_depths_along_z(m, {2, 0}).empty());
}

}  // namespace
}  // namespace cs
