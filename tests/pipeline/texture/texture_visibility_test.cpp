#include "pipeline/texture/texture_visibility.h"
#include "pipeline/texture/harmonic_texture.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cs {
namespace {

// Brute force: for each texel centre, the face of largest interpolated Z among those whose
// closed texture-space triangle contains it.
cv::Mat brute_force_owner(const TriMesh& mesh, const Eigen::MatrixX2d& coords, int W, int H) {
  cv::Mat owner(H, W, CV_32S, cv::Scalar(-1));
  cv::Mat depth(H, W, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector2d a = coords.row(mesh.F(f, 0)), b = coords.row(mesh.F(f, 1)),
                          c = coords.row(mesh.F(f, 2));
    const Eigen::Matrix2d T = (Eigen::Matrix2d() << b - a, c - a).finished();
    if (std::abs(T.determinant()) < 1e-12) continue;
    const Eigen::Matrix2d Ti = T.inverse();
    for (int row = 0; row < H; ++row)
      for (int col = 0; col < W; ++col) {
        const Eigen::Vector2d p(col + 0.5, H - row - 0.5);
        const Eigen::Vector2d l = Ti * (p - a);
        if (l.x() < -1e-9 || l.y() < -1e-9 || l.sum() > 1 + 1e-9) continue;
        const double z = (1 - l.sum()) * mesh.V(mesh.F(f, 0), 2) + l.x() * mesh.V(mesh.F(f, 1), 2) +
                         l.y() * mesh.V(mesh.F(f, 2), 2);
        if (z > depth.at<double>(row, col)) {
          depth.at<double>(row, col) = z;
          owner.at<int>(row, col) = f;
        }
      }
  }
  return owner;
}

TEST(TexelVisibility, EveryTexelIsOwnedByTheNearestFacetThatCoversIt) {
  const auto a = testing::sphere_part({40, 40, 30}, 22, 0, 8, 16);
  const auto b = testing::sphere_part({55, 45, 0}, 25, 35, 8, 16);
  const TriMesh scene = testing::concatenate({&a.mesh, &b.mesh});
  // Harmonic coordinates for a (not the projection), the projection for b.
  Eigen::MatrixX2d coords(scene.V.rows(), 2);
  coords.topRows(a.mesh.V.rows()) = harmonic_texture_coords(a.mesh, a.constraints).coords;
  coords.bottomRows(b.mesh.V.rows()) = b.mesh.V.leftCols<2>();
  const int W = 96, H = 80;
  const TexelVisibility vis = texel_visibility(scene, coords, W, H);
  const cv::Mat expected = brute_force_owner(scene, coords, W, H);
  int owned = 0, mismatches = 0;
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      owned += expected.at<int>(row, col) >= 0;
      mismatches += expected.at<int>(row, col) != vis.owner.at<int>(row, col);
    }
  EXPECT_GT(owned, 2000);
  EXPECT_EQ(mismatches, 0);
  // Owned counts add up to the owned texels; no face owns more than it covers.
  int sum = 0;
  for (int f = 0; f < scene.F.rows(); ++f) {
    sum += vis.owned_texels[static_cast<size_t>(f)];
    EXPECT_LE(vis.owned_texels[static_cast<size_t>(f)], vis.covered_texels[static_cast<size_t>(f)]);
  }
  EXPECT_EQ(sum, owned);
}

TEST(TexelVisibility, TexelCentresFollowTheHalfPixelConvention) {
  // One triangle covering exactly the centres of drawing pixels (2, 1) and (3, 1) of a 6 x 4
  // drawing: texel (col, row) has centre (col + 0.5, H - row - 0.5) in the drawing frame, so
  // row 1 is y = 2.5; the triangle spans y in [2.0, 2.9] and, at y = 2.5, x in [2.0, 4.0].
  TriMesh m;
  m.V.resize(3, 3);
  m.V << 2.0, 2.0, 0, 4.5, 2.4, 0, 2.0, 2.9, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  const Eigen::MatrixX2d coords = m.V.leftCols<2>();
  const auto vis = texel_visibility(m, coords, 6, 4);
  EXPECT_EQ(vis.covered_texels[0], 2);
  EXPECT_EQ(vis.owner.at<int>(1, 2), 0);
  EXPECT_EQ(vis.owner.at<int>(1, 3), 0);
  EXPECT_EQ(cv::countNonZero(vis.owner >= 0), 2);
  EXPECT_TRUE(vis.visible[0]);
  // Clockwise (back-facing) the same triangle still owns its texels but is never visible.
  m.F << 0, 2, 1;
  const auto back = texel_visibility(m, coords, 6, 4);
  EXPECT_EQ(back.owned_texels[0], 2);
  EXPECT_FALSE(back.visible[0]);
}

TEST(TexelVisibility, ASliverSmallerThanATexelIsVisibleUnlessSomethingIsInFrontOfIt) {
  TriMesh m;
  m.V.resize(6, 3);
  // Face 0: a sliver between texel centres, at Z = 5. Face 1: a big triangle at Z = 0 or 10.
  m.V << 2.6, 2.6, 5, 2.9, 2.6, 5, 2.9, 2.9, 5,  //
      0, 0, 0, 8, 0, 0, 0, 8, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const Eigen::MatrixX2d coords = m.V.leftCols<2>();
  auto vis = texel_visibility(m, coords, 8, 8);
  EXPECT_EQ(vis.covered_texels[0], 0);
  EXPECT_TRUE(vis.visible[0]);
  m.V.block(3, 2, 3, 1).setConstant(10);
  vis = texel_visibility(m, coords, 8, 8);
  EXPECT_FALSE(vis.visible[0]);
  EXPECT_TRUE(vis.visible[1]);
}

TEST(TexelVisibility, APartBehindAnotherLosesTheCoveredTexels) {
  // B's front is partly covered by A (nearer the viewer, overlapping in the drawing).
  const auto a = testing::sphere_part({150, 100, 200}, 50, 0, 24, 48);
  const auto b = testing::sphere_part({210, 100, 0}, 70, 0, 24, 48);
  const TriMesh scene = testing::concatenate({&a.mesh, &b.mesh});
  Eigen::MatrixX2d coords(scene.V.rows(), 2);
  coords.topRows(a.mesh.V.rows()) = harmonic_texture_coords(a.mesh, a.constraints).coords;
  coords.bottomRows(b.mesh.V.rows()) = harmonic_texture_coords(b.mesh, b.constraints).coords;
  const TexelVisibility vis = texel_visibility(scene, coords, 320, 200);
  const int fa = static_cast<int>(a.mesh.F.rows());
  const int va = static_cast<int>(a.mesh.V.rows());
  int covered_b = 0, free_b = 0;
  for (int f = 0; f < b.mesh.F.rows(); ++f) {
    const int g = fa + f;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    double z = 0;
    for (int k = 0; k < 3; ++k) {
      centroid += coords.row(scene.F(g, k)).transpose() / 3.0;
      z += b.mesh.V(b.mesh.F(f, k), 2) / 3.0;
    }
    if (z <= 0) {  // B's back: never visible
      EXPECT_FALSE(vis.visible[static_cast<size_t>(g)]);
      continue;
    }
    const double d = (centroid - Eigen::Vector2d(150, 100)).norm();
    if (d < 50 - 4) {
      ++covered_b;
      EXPECT_FALSE(vis.visible[static_cast<size_t>(g)]) << f;
      EXPECT_EQ(vis.owned_texels[static_cast<size_t>(g)], 0) << f;
    } else if (d > 50 + 4) {
      ++free_b;
      EXPECT_TRUE(vis.visible[static_cast<size_t>(g)]) << f;
    }
  }
  EXPECT_GT(covered_b, 50);
  EXPECT_GT(free_b, 200);
  // The covered texels went to A's front.
  for (int row = 0; row < 200; row += 7)
    for (int col = 0; col < 320; col += 7) {
      const Eigen::Vector2d p(col + 0.5, 200 - row - 0.5);
      if ((p - Eigen::Vector2d(150, 100)).norm() > 49) continue;
      const int o = vis.owner.at<int>(row, col);
      ASSERT_GE(o, 0);
      EXPECT_LT(o, fa);
      EXPECT_GT(scene.V(scene.F(o, 0), 2), 200 - 1e-9);  // A's front half (Z >= its centre)
      (void)va;
    }
  // A alone is unaffected: all of its front faces visible.
  int a_front = 0, a_front_visible = 0;
  for (int f = 0; f < fa; ++f) {
    if (a.mesh.V(a.mesh.F(f, 0), 2) + a.mesh.V(a.mesh.F(f, 1), 2) + a.mesh.V(a.mesh.F(f, 2), 2) <=
        3 * 200)
      continue;
    ++a_front;
    a_front_visible += vis.visible[static_cast<size_t>(f)];
  }
  EXPECT_EQ(a_front_visible, a_front);
}

TEST(TexelVisibility, BadInputGivesNoVisibleFaceAndNoCrash) {
  const auto a = testing::sphere_part({40, 40, 0}, 20, 0, 8, 16);
  Eigen::MatrixX2d coords = a.mesh.V.leftCols<2>();
  coords(3, 0) = std::numeric_limits<double>::quiet_NaN();
  const auto vis = texel_visibility(a.mesh, coords, 80, 80);
  for (int f = 0; f < a.mesh.F.rows(); ++f)
    if ((a.mesh.F.row(f).array() == 3).any()) {
      EXPECT_FALSE(vis.visible[static_cast<size_t>(f)]);
    }
  const auto wrong_size = texel_visibility(a.mesh, Eigen::MatrixX2d(3, 2), 80, 80);
  EXPECT_EQ(std::count(wrong_size.visible.begin(), wrong_size.visible.end(), 1), 0);
  const auto empty = texel_visibility(a.mesh, a.mesh.V.leftCols<2>(), 0, -5);
  EXPECT_TRUE(empty.owner.empty());
}

}  // namespace
}  // namespace cs
