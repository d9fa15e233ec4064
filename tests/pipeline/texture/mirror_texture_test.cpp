#include "pipeline/texture/mirror_texture.h"
#include "pipeline/texture/texture_atlas.h"
#include "pipeline/texture/texture_part.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace cs {
namespace {

double face_area(const TriMesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}
double face_z(const TriMesh& m, int f) {
  return (m.V(m.F(f, 0), 2) + m.V(m.F(f, 1), 2) + m.V(m.F(f, 2), 2)) / 3.0;
}

TEST(MirrorTexture, MirrorFacesAreTheFacesOfThePartnerVertices) {
  const auto part = testing::sphere_part({200, 150, 0}, 80, 30, 16, 32);
  const auto mf = mirror_faces(part.mesh.F, part.mirror);
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    const int m = mf[static_cast<size_t>(f)];
    ASSERT_GE(m, 0);
    EXPECT_EQ(mf[static_cast<size_t>(m)], f);
    EXPECT_NE(m, f);  // the lat-long sphere has no face on the seam
    // The mirror face's centroid is the reflection of this one's.
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), cm = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      c += part.mesh.V.row(part.mesh.F(f, k)).transpose() / 3.0;
      cm += part.mesh.V.row(part.mesh.F(m, k)).transpose() / 3.0;
    }
    EXPECT_LT((part.plane.reflect(c) - cm).norm(), 1e-9);
  }
  EXPECT_TRUE(check_mirror_map(part.mirror, static_cast<int>(part.mesh.V.rows())).empty());
  auto broken = part.mirror;
  std::swap(broken[4], broken[7]);
  EXPECT_FALSE(check_mirror_map(broken, static_cast<int>(part.mesh.V.rows())).empty());
  const TexturedPart bad = texture_part(part.mesh, part.plane, broken, part.constraints, 400, 300);
  EXPECT_FALSE(bad.ok());
  // Steps 3-5 on their own refuse mismatched inputs instead of reading past them.
  const Eigen::MatrixX2d coords = part.mesh.V.leftCols<2>();
  const std::vector<std::uint8_t> visible(static_cast<size_t>(part.mesh.F.rows()), 1);
  EXPECT_TRUE(
      texture_part_from_visibility(part.mesh, part.plane, part.mirror, coords, visible).ok());
  EXPECT_FALSE(
      texture_part_from_visibility(part.mesh, part.plane, part.mirror, coords, {1, 0}).ok());
  EXPECT_FALSE(
      texture_part_from_visibility(part.mesh, part.plane, part.mirror, coords.topRows(5), visible)
          .ok());
  TriMesh broken_faces = part.mesh;
  broken_faces.F(2, 1) = -4;
  EXPECT_FALSE(
      texture_part_from_visibility(broken_faces, part.plane, part.mirror, coords, visible).ok());
}

TEST(TexturePart, AtAngleZeroTheFrontIsSeenTheBackIsNotAndTheBackGetsTheMirroredFront) {
  const auto part = testing::sphere_part({200, 150, 0}, 80, 0, 32, 64);
  const TexturedPart t =
      texture_part(part.mesh, part.plane, part.mirror, part.constraints, 400, 300);
  ASSERT_TRUE(t.ok()) << t.error;
  double front = 0, front_seen = 0;
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    if (face_z(part.mesh, f) > 0) {
      front += face_area(part.mesh, f);
      front_seen += t.visible[static_cast<size_t>(f)] ? face_area(part.mesh, f) : 0;
    } else {
      EXPECT_FALSE(t.visible[static_cast<size_t>(f)]) << f;
    }
  }
  EXPECT_NEAR(front, 2 * M_PI * 80 * 80, 0.01 * front);
  EXPECT_GT(front_seen, 0.995 * front);
  EXPECT_EQ(t.mirroring.source_side, 1);  // the plane's normal is +Z: the front is positive
  EXPECT_EQ(t.mirroring.visible_area_negative, 0);
  EXPECT_NEAR(t.mirroring.visible_area_positive, front_seen, 1e-6 * front);
  const auto side = vertex_sides(part.mesh, part.plane, part.mirror);
  for (int v = 0; v < part.mesh.V.rows(); ++v) {
    const int m = part.mirror[static_cast<size_t>(v)];
    if (side[static_cast<size_t>(v)] < 0) {
      EXPECT_EQ(t.coords.row(v), t.harmonic_coords.row(m)) << v;
      EXPECT_EQ(t.coords.row(v), t.coords.row(m)) << v;
    } else {
      EXPECT_EQ(t.coords.row(v), t.harmonic_coords.row(v)) << v;
    }
  }
  // Ill-textured: exactly the unseen front faces and their mirror images.
  int ill = 0, unseen_front = 0;
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    ill += t.ill_textured[static_cast<size_t>(f)];
    unseen_front += face_z(part.mesh, f) > 0 && !t.visible[static_cast<size_t>(f)];
  }
  EXPECT_EQ(ill, 2 * unseen_front);
}

TEST(TexturePart, AtNinetyDegreesBothHalvesAreSeenAndTheFarSideIsIllTextured) {
  const auto part = testing::sphere_part({200, 150, 0}, 80, 90, 32, 64);
  const TexturedPart t =
      texture_part(part.mesh, part.plane, part.mirror, part.constraints, 400, 300);
  ASSERT_TRUE(t.ok()) << t.error;
  const double quarter = M_PI * 80 * 80;  // a quarter of the sphere: one half's front
  EXPECT_GT(t.mirroring.visible_area_positive, 0.98 * quarter);
  EXPECT_GT(t.mirroring.visible_area_negative, 0.98 * quarter);
  EXPECT_LT(t.mirroring.visible_area_positive, 1.01 * quarter);
  EXPECT_NE(t.mirroring.source_side, 0);
  // Mirroring across a plane that contains the view direction keeps Z: the far side (Z < 0) of
  // both halves is seen neither directly nor through the mirror.
  double ill_area = 0;
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    const bool far = face_z(part.mesh, f) < 0;
    if (far) {
      EXPECT_TRUE(t.ill_textured[static_cast<size_t>(f)]) << f;
    }
    ill_area += t.ill_textured[static_cast<size_t>(f)] ? face_area(part.mesh, f) : 0;
  }
  EXPECT_NEAR(ill_area, 2 * quarter, 0.03 * quarter);
}

PartResult as_part(const testing::SpherePart& s) {
  PartResult p;
  p.mesh = s.mesh;
  p.plane = s.plane;
  p.mirror = s.mirror;
  p.constraints = s.constraints;
  return p;
}

TEST(TexturePart, FacesWhoseCopiedTextureIsHiddenUseTheSeenFaceOfTheirPair) {
  // B at 90 degrees (halves: below / above Y = 150) with two parts in front of it: a large one
  // over the upper half, a small one over the lower half. The lower half is better seen and is
  // copied up; where the small part hides it, the upper half's own view is used instead.
  const auto b = testing::sphere_part({200, 150, 0}, 80, 90, 32, 64);
  const auto big = testing::sphere_part({160, 195, 150}, 30, 0, 16, 32);
  const auto small = testing::sphere_part({240, 110, 150}, 16, 0, 16, 32);
  const auto textured = texture_parts({as_part(b), as_part(big), as_part(small)}, 400, 300);
  ASSERT_EQ(textured.size(), 3u);
  const TexturedPart& t = textured[0];
  ASSERT_TRUE(t.ok()) << t.error;
  ASSERT_EQ(t.corner_coords.rows(), 3 * b.mesh.F.rows());
  EXPECT_EQ(t.mirroring.source_side, 1);  // the plane's normal is -Y: below is positive
  EXPECT_GT(t.mirroring.visible_area_positive, t.mirroring.visible_area_negative);
  const auto fside = face_sides(b.mesh.F, vertex_sides(b.mesh, b.plane, b.mirror));
  int own = 0, from_mirror = 0, ill = 0, neither = 0;
  for (int f = 0; f < b.mesh.F.rows(); ++f) {
    const auto fs = static_cast<size_t>(f);
    const int m = t.mirror_face[fs];
    const bool seen = t.visible[fs], mirror_seen = t.visible[static_cast<size_t>(m)];
    neither += !seen && !mirror_seen;
    ill += t.ill_textured[fs];
    EXPECT_EQ(t.ill_textured[fs], !seen && !mirror_seen);
    const bool use_own = fside[fs] < 0 && !mirror_seen && seen;
    const bool use_mirror = fside[fs] > 0 && !seen && mirror_seen;
    own += use_own;
    from_mirror += use_mirror;
    for (int k = 0; k < 3; ++k) {
      const int v = b.mesh.F(f, k);
      Eigen::RowVector2d expected = t.coords.row(v);
      if (use_own) expected = t.harmonic_coords.row(v);
      if (use_mirror) expected = t.harmonic_coords.row(b.mirror[static_cast<size_t>(v)]);
      EXPECT_EQ(t.corner_coords.row(3 * f + k), expected) << f;
    }
  }
  EXPECT_GT(own, 20);
  EXPECT_GT(from_mirror, 20);
  EXPECT_EQ(ill, neither);
  EXPECT_GT(ill, 0);
}

TEST(TexturePart, ACoveredPartIsIllTexturedExactlyWhereItAndItsMirrorAreHidden) {
  // Part B at angle 0 behind part A: B's covered front faces and their mirror images (B's back)
  // are ill-textured, nothing else of B.
  const auto a = testing::sphere_part({150, 100, 200}, 50, 0, 24, 48);
  const auto b = testing::sphere_part({210, 100, 0}, 70, 0, 24, 48);
  const auto textured = texture_parts({as_part(a), as_part(b)}, 320, 200);
  ASSERT_EQ(textured.size(), 2u);
  ASSERT_TRUE(textured[0].ok() && textured[1].ok());
  for (auto x : textured[0].ill_textured) EXPECT_EQ(x, 0);
  const TexturedPart& t = textured[1];
  int checked_in = 0, checked_out = 0;
  for (int f = 0; f < b.mesh.F.rows(); ++f) {
    const int front = face_z(b.mesh, f) > 0 ? f : t.mirror_face[static_cast<size_t>(f)];
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k)
      centroid += t.harmonic_coords.row(b.mesh.F(front, k)).transpose() / 3;
    const double d = (centroid - Eigen::Vector2d(150, 100)).norm();
    if (d < 50 - 4) {
      ++checked_in;
      EXPECT_TRUE(t.ill_textured[static_cast<size_t>(f)]) << f;
    } else if (d > 50 + 4) {
      ++checked_out;
      EXPECT_FALSE(t.ill_textured[static_cast<size_t>(f)]) << f;
    }
  }
  EXPECT_GT(checked_in, 100);
  EXPECT_GT(checked_out, 1000);
  // Alone, B is fully textured.
  const TexturedPart alone = texture_part(b.mesh, b.plane, b.mirror, b.constraints, 320, 200);
  EXPECT_EQ(std::count(alone.ill_textured.begin(), alone.ill_textured.end(), 1), 0);
}

}  // namespace
}  // namespace cs

namespace cs {
namespace {

TEST(TexturePart, RandomGarbageNeverCrashes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-50, 250);
  int textured = 0, refused = 0;
  for (int round = 0; round < 40; ++round) {
    const int n = 3 + static_cast<int>(rng() % 40), nf = static_cast<int>(rng() % 60);
    TriMesh m;
    m.V.resize(n, 3);
    for (int i = 0; i < m.V.size(); ++i) m.V.data()[i] = coord(rng);
    if (round % 5 == 0) m.V(0, 1) = std::numeric_limits<double>::quiet_NaN();
    m.F.resize(nf, 3);
    for (int i = 0; i < m.F.size(); ++i)
      m.F.data()[i] = static_cast<int>(rng() % static_cast<unsigned>(n + (round % 7 == 0 ? 3 : 0)));
    std::vector<int> mirror(static_cast<size_t>(n));
    for (int v = 0; v < n; ++v) mirror[static_cast<size_t>(v)] = v ^ (round % 3 == 0 ? 0 : 1);
    if (n % 2 == 1 && round % 3 != 0) mirror.back() = n - 1;
    std::vector<ProjectionConstraint> constraints;
    for (int k = 0; k < 3; ++k)
      constraints.push_back(
          {static_cast<int>(rng() % static_cast<unsigned>(n)), {coord(rng), coord(rng)}});
    Plane plane;
    plane.offset = -100;
    const TexturedPart t = texture_part(m, plane, mirror, constraints, 200, 200);
    if (!t.ok()) {
      ++refused;
      EXPECT_FALSE(t.error.empty());
      continue;
    }
    ++textured;
    EXPECT_EQ(t.ill_textured.size(), static_cast<size_t>(nf));
    const TextureAtlas a = pack_texture_atlas_corners(
        m, t.corner_coords, t.ill_textured, cv::Mat(200, 200, CV_8UC3, cv::Scalar(9, 9, 9)));
    if (a.ok()) {
      EXPECT_GE(a.textured.uv.minCoeff(), 0.0);
      EXPECT_LE(a.textured.uv.maxCoeff(), 1.0);
    }
  }
  EXPECT_GT(textured, 10);
  EXPECT_GT(refused, 5);
}

}  // namespace
}  // namespace cs
