// Texturing a part made by the real modeller: an oblique spheroid with landmarks and a midline.
#include "pipeline/modeling/model_part.h"
#include "pipeline/texture/texture_part.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <map>

namespace cs {
namespace {

TEST(TextureModelledPart, ObliqueSpheroidIsTexturedFromItsNearHalf) {
  const auto truth = testing::Spheroid::oblique(40, 20);
  PartModeler modeler;
  ASSERT_TRUE(modeler.build(testing::spheroid_part_input(truth, true, true))) << modeler.error();
  const PartModel& m = modeler.model();
  const std::vector<int>& mirror = modeler.topology().mirror;
  const TexturedPart t = texture_part(m.mesh, m.plane, mirror, m.active_constraints, 600, 500);
  ASSERT_TRUE(t.ok()) << t.error;
  EXPECT_EQ(t.unanchored_vertices, 0);

  std::map<int, int> count;
  for (const auto& c : m.active_constraints) ++count[c.vertex];
  for (const auto& c : m.active_constraints) {
    if (count[c.vertex] != 1) continue;
    EXPECT_EQ(t.harmonic_coords(c.vertex, 0), c.target.x());
    EXPECT_EQ(t.harmonic_coords(c.vertex, 1), c.target.y());
  }
  // The plane leans toward the viewer: its positive half is the better seen one.
  EXPECT_EQ(t.mirroring.source_side, 1);
  EXPECT_GT(t.mirroring.visible_area_positive, 1.5 * t.mirroring.visible_area_negative);

  const Eigen::MatrixX3d normals = face_normals(m.mesh.V, m.mesh.F);
  const auto fside = face_sides(m.mesh.F, vertex_sides(m.mesh, m.plane, mirror));
  double area = 0, ill_area = 0;
  int facing = 0, facing_seen = 0, away = 0, away_seen = 0;
  for (int f = 0; f < m.mesh.F.rows(); ++f) {
    const auto fs = static_cast<size_t>(f);
    EXPECT_GE(t.mirror_face[fs], 0) << f;
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)),
                          c = m.mesh.V.row(m.mesh.F(f, 2));
    const double fa = 0.5 * (b - a).cross(c - a).norm();
    area += fa;
    ill_area += t.ill_textured[fs] ? fa : 0;
    if (normals(f, 2) > 0.3 && fside[fs] > 0) {
      ++facing;
      facing_seen += t.visible[fs];
    }
    // Turned away from the viewer: not seen, but for a few faces that straddle the outline just
    // past the mesh's own silhouette (the outline constraints sit on vertices, the silhouette
    // between them), which the harmonic map keeps unfolded.
    if (normals(f, 2) < -0.05) ++away;
    if (normals(f, 2) < -0.05 && t.visible[fs]) ++away_seen;
    if (normals(f, 2) < -0.25) {
      EXPECT_FALSE(t.visible[fs]) << f;
    }
  }
  EXPECT_GT(facing, 100);
  EXPECT_GT(away, 100);
  EXPECT_LT(away_seen, 0.02 * away);
  EXPECT_GT(facing_seen, 0.97 * facing);
  // Tilted by 40 degrees: a band seen neither directly nor in the mirror remains.
  EXPECT_GT(ill_area, 0.01 * area);
  EXPECT_LT(ill_area, 0.35 * area);
}

}  // namespace
}  // namespace cs
