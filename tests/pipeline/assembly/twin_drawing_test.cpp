// The far twin, hidden behind a body and the near twin in a drawing, shows the near twin's
// colours after the transfer, and none of what covers it.
#include "pipeline/assembly/twin_texture_transfer.h"
#include "tests/pipeline/assembly/twin_fixtures.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace cs {
namespace {

constexpr int kWidth = 900, kHeight = 800;
const cv::Vec3b kBody(128, 128, 128), kFarLeg(230, 200, 160), kToe(0, 0, 0);
const cv::Vec3b kBands[3] = {{40, 40, 220}, {40, 200, 40}, {220, 120, 30}};

cv::Point to_pixel(const Eigen::Vector2d& xy) {
  return {static_cast<int>(std::lround(xy.x())), static_cast<int>(std::lround(kHeight - xy.y()))};
}

void fill(cv::Mat& image, const std::vector<Eigen::Vector2d>& outline, const cv::Scalar& colour) {
  std::vector<cv::Point> points;
  for (const auto& p : outline) points.push_back(to_pixel(p));
  cv::fillPoly(image, std::vector<std::vector<cv::Point>>{points}, colour);
}

// Colour of the drawing at drawing-frame point xy (nearest pixel).
cv::Vec3b sample(const cv::Mat& image, const Eigen::Vector2d& xy) {
  const cv::Point p = to_pixel(xy);
  if (p.x < 0 || p.y < 0 || p.x >= image.cols || p.y >= image.rows) return {255, 255, 255};
  return image.at<cv::Vec3b>(p);
}

bool near_leg_colour(const cv::Vec3b& c) {
  return c == kToe || c == kBands[0] || c == kBands[1] || c == kBands[2];
}

TEST(TwinDrawing, FarLegShowsTheNearLegsColoursNotWhatCoversIt) {
  // Near leg: its coordinates are where it is drawn. Far leg: bent, turned, behind the body.
  TwinSide near = testing::make_twin(testing::leg_outline(), {370, 600}, 1500);
  for (Eigen::Index v = 0; v < near.mesh.V.rows(); ++v)
    near.drawing_coords.row(v) = near.mesh.V.row(v).head<2>();
  const testing::Similarity motion{0.25, 0.9, {180, -60}};
  auto bend = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    const double depth = std::max(0.0, 600.0 - p.y()) / 180.0;
    const Eigen::Vector2d hip(370, 600);
    const Eigen::Vector2d xy = hip + Eigen::Rotation2Dd(0.15 * depth * depth) * (p - hip);
    return motion.apply({xy.x(), xy.y(), 0}).head<2>();
  };
  std::vector<Eigen::Vector2d> far_outline;
  for (const auto& p : testing::leg_outline()) far_outline.push_back(bend(p));
  TwinSide far = testing::make_twin(far_outline, motion.apply({370, 600, 0}).head<2>(), 1200);
  for (Eigen::Index v = 0; v < far.mesh.V.rows(); ++v)
    far.drawing_coords.row(v) = far.mesh.V.row(v).head<2>();

  // The drawing: far leg, the body over it, the near leg on top (bands 20 px high, black toe).
  cv::Mat drawing(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  fill(drawing, far_outline, cv::Scalar(kFarLeg[0], kFarLeg[1], kFarLeg[2]));
  cv::ellipse(drawing, cv::Point(560, 330), cv::Size(140, 90), 0, 0, 360,
              cv::Scalar(kBody[0], kBody[1], kBody[2]), cv::FILLED);
  cv::Mat near_mask(kHeight, kWidth, CV_8U, cv::Scalar(0));
  fill(near_mask, testing::leg_outline(), cv::Scalar(255));
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      if (!near_mask.at<uchar>(y, x)) continue;
      const double Y = kHeight - y;
      drawing.at<cv::Vec3b>(y, x) =
          x > 410 && Y < 460 ? kToe : kBands[static_cast<int>((600 - Y) / 20) % 3];
    }

  auto shares = [&](const Eigen::MatrixX2d& coords) {
    int leg = 0, cover = 0;
    for (Eigen::Index v = 0; v < coords.rows(); ++v) {
      const cv::Vec3b c = sample(drawing, coords.row(v).transpose());
      leg += near_leg_colour(c);
      cover += c == kBody || c == kFarLeg;
    }
    return std::make_pair(static_cast<double>(leg) / static_cast<double>(coords.rows()),
                          static_cast<double>(cover) / static_cast<double>(coords.rows()));
  };
  const auto [leg_before, cover_before] = shares(far.drawing_coords);
  const TwinTransfer t = transfer_twin_texture(near, far);
  ASSERT_TRUE(t.ok()) << t.error;
  const auto [leg_after, cover_after] = shares(t.far_coords);
  std::printf(
      "[ twin     ] far leg vertices on near-leg colours: %.1f%% before, %.1f%% after; "
      "on body or own paint: %.1f%% before, %.2f%% after\n",
      100 * leg_before, 100 * leg_after, 100 * cover_before, 100 * cover_after);
  EXPECT_GT(cover_before, 0.3);  // the set-up: the body covers much of the far leg
  EXPECT_GT(leg_after, 0.99);
  EXPECT_LT(cover_after, 0.01);  // at most rounding at the near outline
  // The toe is where the foot is: far vertices near the far toe tip sample black.
  const Eigen::Vector2d toe_tip = bend({430, 432});
  int toe = 0, toe_black = 0;
  for (Eigen::Index v = 0; v < far.mesh.V.rows(); ++v)
    if ((far.mesh.V.row(v).head<2>().transpose() - toe_tip).norm() < 8) {
      ++toe;
      toe_black += sample(drawing, t.far_coords.row(v).transpose()) == kToe;
    }
  EXPECT_GT(toe, 4);
  EXPECT_EQ(toe_black, toe);
}

}  // namespace
}  // namespace cs
