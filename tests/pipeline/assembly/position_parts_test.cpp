// Central and biased positioning (paper 5.2) on generated parts with known depths.
#include "pipeline/assembly/position_parts.h"

#include "pipeline/assembly/union_parts.h"

#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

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
  PositionPartsOptions paper;  // the paper's rules: planes not shared
  paper.share_parent_plane = false;
  const std::vector<PartPlacement> placed = position_parts(ann, parts, paper);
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
  PositionPartsOptions paper;
  paper.share_parent_plane = false;
  const std::vector<PartPlacement> placed = position_parts(ann, parts, paper);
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

// A head modelled on a plane parallel to the body's is put on the body's: one plane of symmetry.
TEST(PositionParts, APartOnItsParentsPlaneSharesIt) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("head", spheroid({450, 300, 20}, 60, 50, {1, 0, 0}), 0, -1, ann, parts);
  // The creature turned 40 degrees about the vertical through the body's centre: parallel planes
  // that do not coincide (the head's 20 px in front of the body's).
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d centre(300, 250, 0);
  for (PartResult& p : parts) {
    for (Eigen::Index v = 0; v < p.mesh.V.rows(); ++v)
      p.mesh.V.row(v) = (R * (Eigen::Vector3d(p.mesh.V.row(v)) - centre) + centre).transpose();
    p.pivot = R * (p.pivot - centre) + centre;
    p.plane.normal = R * Eigen::Vector3d::UnitZ();
    p.plane.offset = -p.plane.normal.dot(p.pivot);
  }
  EXPECT_NEAR(parts[0].plane.signed_distance(parts[1].pivot), 20.0, 1e-9);
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  EXPECT_EQ(placed[1].rule, PartPlacement::Rule::kCoplanar);
  EXPECT_NEAR(parts[1].plane.normal.dot(parts[0].plane.normal), 1.0, 1e-12);
  EXPECT_NEAR(parts[1].plane.offset, parts[0].plane.offset, 1e-9);
  EXPECT_NEAR(parts[0].plane.signed_distance(parts[1].pivot), 0.0, 1e-9);
  EXPECT_TRUE(placed[1].fallbacks.empty());
}

// Contract: a part that its depth_offset moves off its parent is pulled back until it touches.
TEST(PositionParts, ADepthOffsetThatPushesAPartOffItsParentIsPulledBack) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("head", spheroid({450, 300, 20}, 60, 50, {1, 0, 0}), 0, -1, ann, parts);
  ann.parts[1].depth_offset = 400;  // in front of the body by far
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  EXPECT_EQ(placed[1].rule, PartPlacement::Rule::kCoplanar);  // at z = 0, then 400 px forward
  ASSERT_EQ(placed[1].fallbacks.size(), 1u);
  EXPECT_NE(placed[1].fallbacks[0].find("depth_offset"), std::string::npos)
      << placed[1].fallbacks[0];
  EXPECT_TRUE(solids_intersect(parts[1].mesh, parts[0].mesh));
  // As far forward as still touches: the body's front at the head's overlap is below z = 80, and
  // the head (50 deep) reaches at most 2 px into it.
  EXPECT_GT(placed[1].dz, 20.0);
  EXPECT_LT(placed[1].dz, 380.0);
  EXPECT_NEAR(parts[1].pivot.z(), 20.0 + placed[1].dz, 1e-9);
  // 1 px further forward and they no longer meet.
  TriMesh ahead = parts[1].mesh;
  ahead.V.col(2).array() += 3.0;
  EXPECT_FALSE(solids_intersect(ahead, parts[0].mesh));
}

// A part attached by name whose outline does not reach its parent is moved until they overlap.
TEST(PositionParts, APartWhoseOutlineMissesItsParentIsMovedToTouchIt) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({250, 250, 0}, 120, 70, {1, 0, 0}), -1, -1, ann, parts);
  add_part("tail", spheroid({470, 250, 0}, 60, 20, {1, 0, 0}), 0, -1, ann, parts);
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  ASSERT_EQ(placed[1].fallbacks.size(), 1u);
  EXPECT_NE(placed[1].fallbacks[0].find("moved toward it"), std::string::npos)
      << placed[1].fallbacks[0];
  EXPECT_TRUE(solids_intersect(parts[1].mesh, parts[0].mesh));
  // It moved left by about the 40 px gap (plus at most the 2 px overlap), not onto the body.
  const double left = 470.0 - parts[1].mesh.V.col(0).mean();
  EXPECT_GT(left, 39.0);
  EXPECT_LT(left, 43.0);
}

TEST(PositionParts, APartThatMeetsItsParentHasNoFallback) {
  Annotations ann = empty_annotations();
  std::vector<PartResult> parts;
  add_part("body", spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), -1, -1, ann, parts);
  add_part("head", spheroid({450, 300, 20}, 60, 50, {1, 0, 0}), 0, -1, ann, parts);
  ann.parts[1].depth_offset = 10;
  const std::vector<PartPlacement> placed = position_parts(ann, parts);
  EXPECT_TRUE(placed[1].fallbacks.empty());
  EXPECT_DOUBLE_EQ(placed[1].dz, -20.0 + 10.0);  // onto the body's plane, then the offset
}

}  // namespace
}  // namespace cs
