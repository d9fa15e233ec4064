#include "pipeline/texture/texture_atlas.h"
#include "pipeline/texture/texture_part.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cs {
namespace {

// Bilinear sample of a BGR image at continuous texel position (col, row), texel centres at
// (c + 0.5, r + 0.5), clamped at the border.
cv::Vec3d sample(const cv::Mat& img, double col, double row) {
  const double x = col - 0.5, y = row - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  cv::Vec3d out(0, 0, 0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int cx = std::clamp(x0 + dx, 0, img.cols - 1),
                cy = std::clamp(y0 + dy, 0, img.rows - 1);
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      const cv::Vec3b p = img.at<cv::Vec3b>(cy, cx);
      out += w * cv::Vec3d(p[0], p[1], p[2]);
    }
  return out;
}
cv::Vec3d sample_drawing(const cv::Mat& drawing, const Eigen::Vector2d& xy) {
  return sample(drawing, xy.x(), drawing.rows - xy.y());
}
cv::Vec3d sample_atlas(const cv::Mat& atlas, const Eigen::Vector2d& uv) {
  return sample(atlas, uv.x() * atlas.cols, (1 - uv.y()) * atlas.rows);
}

// Fine detail (a 4-pixel checker and a 6-pixel sine): half a texel off shows as tens of levels.
cv::Mat detailed_drawing(int W, int H) {
  cv::Mat img(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      img.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(128 + 100 * std::sin(c / 1.0)),
                    ((c / 4 + r / 4) % 2) ? 220 : 30, static_cast<uchar>(r * 255 / H));
  return img;
}
cv::Mat smooth_drawing(int W, int H) {
  cv::Mat img(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(c * 255 / W),
                                          static_cast<uchar>(128 + 80 * std::sin(r / 40.0)),
                                          static_cast<uchar>((r + c) * 255 / (W + H)));
  return img;
}

class AtlasOfASphere : public ::testing::Test {
 protected:
  void SetUp() override {
    part = testing::sphere_part({200, 150, 0}, 80, 90, 24, 48);
    textured = texture_part(part.mesh, part.plane, part.mirror, part.constraints, 400, 300);
    ASSERT_TRUE(textured.ok()) << textured.error;
  }
  testing::SpherePart part;
  TexturedPart textured;
};

TEST_F(AtlasOfASphere, UvsSampleTheSameDrawingColourAsTheDrawingCoordinates) {
  const cv::Mat drawing = detailed_drawing(400, 300);
  const TextureAtlas atlas =
      pack_texture_atlas_corners(part.mesh, textured.corner_coords, textured.ill_textured, drawing);
  ASSERT_TRUE(atlas.ok()) << atlas.error;
  const TexturedMesh& t = atlas.textured;
  EXPECT_EQ(atlas.layout.density, 1.0);
  ASSERT_EQ(t.face_uv.rows(), part.mesh.F.rows());
  EXPECT_GE(t.uv.minCoeff(), 0.0);
  EXPECT_LE(t.uv.maxCoeff(), 1.0);
  EXPECT_EQ(t.ill_textured, textured.ill_textured);
  double worst = 0;
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    Eigen::Vector2d xy = Eigen::Vector2d::Zero(), uv = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      xy += textured.corner_coords.row(3 * f + k).transpose() / 3.0;
      uv += t.uv.row(t.face_uv(f, k)).transpose() / 3.0;
    }
    worst = std::max(
        worst, cv::norm(sample_drawing(drawing, xy) - sample_atlas(t.texture, uv), cv::NORM_INF));
  }
  EXPECT_LE(worst, 1.0);
  // Corners that share a vertex and coordinates share a uv row: no seams but real ones.
  EXPECT_LT(t.uv.rows(), 3 * part.mesh.F.rows() / 2);
  EXPECT_GE(t.uv.rows(), part.mesh.V.rows());
}

TEST(TextureAtlas, DrawingPixelCentresLandOnTexelCentres) {
  const auto part = testing::sphere_part({200, 150, 0}, 80, 0, 24, 48);
  const TexturedPart textured =
      texture_part(part.mesh, part.plane, part.mirror, part.constraints, 400, 300);
  ASSERT_TRUE(textured.ok());
  const cv::Mat drawing = detailed_drawing(400, 300);
  const TextureAtlas atlas =
      pack_texture_atlas(part.mesh, textured.coords, textured.ill_textured, drawing);
  ASSERT_TRUE(atlas.ok());
  const auto& L = atlas.layout;
  const int W = atlas.textured.texture.cols, H = atlas.textured.texture.rows;
  // The crop: the outline's disc (radius 80 around (200, 150)) plus 2 pixels of padding.
  EXPECT_EQ(L.crop, cv::Rect(118, 68, 164, 164));
  for (int j = L.crop.y; j < L.crop.y + L.crop.height; j += 13)
    for (int i = L.crop.x; i < L.crop.x + L.crop.width; i += 11) {
      const Eigen::Vector2d uv = atlas_uv(L, W, H, {i + 0.5, 300 - j - 0.5});
      EXPECT_DOUBLE_EQ(uv.x(), (i - L.crop.x + 0.5) / W);
      EXPECT_DOUBLE_EQ(uv.y(), 1 - (j - L.crop.y + 0.5) / H);
      EXPECT_EQ(atlas.textured.texture.at<cv::Vec3b>(j - L.crop.y, i - L.crop.x),
                drawing.at<cv::Vec3b>(j, i));
    }
}

TEST_F(AtlasOfASphere, ReservesFreeRoomForTheIllTexturedRegionAndKeepsDensityOneWhenItFits) {
  const cv::Mat drawing = smooth_drawing(400, 300);
  const TextureAtlas atlas =
      pack_texture_atlas_corners(part.mesh, textured.corner_coords, textured.ill_textured, drawing);
  ASSERT_TRUE(atlas.ok());
  const auto& L = atlas.layout;
  const cv::Mat& tex = atlas.textured.texture;
  EXPECT_NEAR(L.ill_area_px2, 2 * M_PI * 80 * 80, 0.05 * 2 * M_PI * 80 * 80);  // the far half
  EXPECT_GE(L.reserved.area(), 1.5 * L.ill_area_px2);
  EXPECT_EQ(L.reserve_shortfall_texels, 0);
  EXPECT_TRUE((L.reserved & L.crop_in_atlas).empty());
  EXPECT_EQ(L.reserved & cv::Rect(0, 0, tex.cols, tex.rows), L.reserved);
  EXPECT_EQ(cv::countNonZero(cv::Mat(tex(L.reserved) != cv::Scalar(128, 128, 128)).reshape(1)), 0);
  EXPECT_LE(std::max(tex.cols, tex.rows), 2048);

  // Room for the crop but not the whole reserve: density stays 1, the reserve gets what is left.
  TextureAtlasOptions tight;
  tight.max_edge = 300;
  const TextureAtlas t2 = pack_texture_atlas_corners(part.mesh, textured.corner_coords,
                                                     textured.ill_textured, drawing, tight);
  ASSERT_TRUE(t2.ok());
  EXPECT_EQ(t2.layout.density, 1.0);
  EXPECT_LE(std::max(t2.textured.texture.cols, t2.textured.texture.rows), 300);
  EXPECT_GT(t2.layout.reserve_shortfall_texels, 0);
  const cv::Size c = t2.layout.crop.size();
  EXPECT_EQ(t2.layout.reserved.area(),
            std::max(c.width * (300 - c.height), c.height * (300 - c.width)));
}

TEST_F(AtlasOfASphere, DownscalesWhenTheCropExceedsTheLargestEdge) {
  const cv::Mat drawing = smooth_drawing(400, 300);
  TextureAtlasOptions small;
  small.max_edge = 100;
  const TextureAtlas atlas = pack_texture_atlas_corners(part.mesh, textured.corner_coords,
                                                        textured.ill_textured, drawing, small);
  ASSERT_TRUE(atlas.ok());
  const auto& L = atlas.layout;
  const TexturedMesh& t = atlas.textured;
  EXPECT_LE(std::max(t.texture.cols, t.texture.rows), 100);
  EXPECT_LT(L.density, 1.0);
  EXPECT_GT(L.density, 0.15);
  EXPECT_GE(std::max(t.texture.cols, t.texture.rows), 95);  // the edge is used, not wasted
  EXPECT_GT(L.reserved.area(), 0);
  double worst = 0;
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    Eigen::Vector2d xy = Eigen::Vector2d::Zero(), uv = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      xy += textured.corner_coords.row(3 * f + k).transpose() / 3.0;
      uv += t.uv.row(t.face_uv(f, k)).transpose() / 3.0;
    }
    worst = std::max(
        worst, cv::norm(sample_drawing(drawing, xy) - sample_atlas(t.texture, uv), cv::NORM_INF));
  }
  EXPECT_LE(worst, 3.0);  // area-averaged gradients: the same colour up to the filter
}

TEST_F(AtlasOfASphere, BadInputIsRefusedWithAMessage) {
  const cv::Mat drawing = smooth_drawing(400, 300);
  EXPECT_FALSE(
      pack_texture_atlas(part.mesh, textured.coords, textured.ill_textured, cv::Mat()).ok());
  EXPECT_FALSE(pack_texture_atlas(part.mesh, Eigen::MatrixX2d(3, 2), {}, drawing).ok());
  EXPECT_FALSE(pack_texture_atlas(part.mesh, textured.coords, {1, 0}, drawing).ok());
  Eigen::MatrixX2d far = textured.coords.array() + 5000.0;
  const TextureAtlas off = pack_texture_atlas(part.mesh, far, {}, drawing);
  EXPECT_FALSE(off.ok());
  EXPECT_FALSE(off.error.empty());
  TextureAtlasOptions zero;
  zero.max_edge = 0;
  EXPECT_FALSE(pack_texture_atlas(part.mesh, textured.coords, {}, drawing, zero).ok());
  cv::Mat gray(300, 400, CV_8UC1, cv::Scalar(77));
  const TextureAtlas g = pack_texture_atlas(part.mesh, textured.coords, {}, gray);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g.textured.texture.type(), CV_8UC3);
  EXPECT_EQ(g.textured.texture.at<cv::Vec3b>(5, 5), cv::Vec3b(77, 77, 77));
}

}  // namespace
}  // namespace cs
