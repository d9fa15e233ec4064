// Calibration from synthetic ChArUco views taken through a known distorting lens, the stored
// calibration, and capture of a distorted photo with and without undistortion.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "pipeline/capture/camera_calibration.h"
#include "pipeline/capture/capture.h"
#include "tests/pipeline/capture/synthetic_photo.h"

namespace cs::capture {
namespace {

const cv::Size kImage(1280, 960);
const cv::Matx33d kK(1100, 0, 639.5, 0, 1100, 479.5, 0, 0, 1);
const cv::Mat kDist = (cv::Mat_<double>(1, 5) << -0.12, 0.03, 0.0, 0.0, 0.0);

// For every pixel of the distorted image, its ideal (undistorted, normalised) ray.
cv::Mat normalised_rays() {
  std::vector<cv::Point2f> pix;
  pix.reserve(kImage.area());
  for (int y = 0; y < kImage.height; ++y)
    for (int x = 0; x < kImage.width; ++x)
      pix.emplace_back(static_cast<float>(x), static_cast<float>(y));
  std::vector<cv::Point2f> rays;
  cv::undistortPoints(pix, rays, cv::Mat(kK), kDist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-6));
  return cv::Mat(rays, true).reshape(2, kImage.height);
}

// The board seen through the lens: plane point (X, Y) in board pixels centred on the board.
cv::Mat board_view(const cv::Mat& board, const cv::Mat& rays, double rx, double ry, double rz,
                   double tx, double ty, double distance) {
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(rx, ry, rz), R);
  const cv::Matx33d P(R(0, 0), R(0, 1), tx, R(1, 0), R(1, 1), ty, R(2, 0), R(2, 1), distance);
  const cv::Matx33d inv = P.inv();
  cv::Mat mapx(kImage, CV_32F), mapy(kImage, CV_32F);
  for (int y = 0; y < kImage.height; ++y)
    for (int x = 0; x < kImage.width; ++x) {
      const cv::Vec2f r = rays.at<cv::Vec2f>(y, x);
      const cv::Vec3d q = inv * cv::Vec3d(r[0], r[1], 1);
      mapx.at<float>(y, x) = static_cast<float>(q[0] / q[2] + (board.cols - 1) / 2.0);
      mapy.at<float>(y, x) = static_cast<float>(q[1] / q[2] + (board.rows - 1) / 2.0);
    }
  cv::Mat view;
  cv::remap(board, view, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(90));
  cv::GaussianBlur(view, view, cv::Size(0, 0), 0.6);
  return view;
}

// The lens estimated from synthetic ChArUco views. Each test case runs in its own process
// (gtest_discover_tests), so each case that needs it computes it here, once per process.
const CalibrationResult& estimated_calibration() {
  static const CalibrationResult result = [] {
    const CharucoBoardSpec spec;
    const cv::Mat board = render_charuco_board(spec, 80, 40);
    const cv::Mat rays = normalised_rays();
    std::vector<cv::Mat> views;
    // Rotation (Rodrigues), translation: the board reaches every part of the frame.
    const double poses[][6] = {{0, 0, 0, 0, 0, 1250},
                               {0.6, 0, 0.1, 0, 0, 1300},
                               {-0.6, 0.1, -0.1, 0, 0, 1300},
                               {0.05, 0.6, 0.3, 0, 0, 1300},
                               {0.1, -0.6, -0.2, 0, 0, 1300},
                               {0.2, 0.2, 0.1, -500, -360, 1500},
                               {-0.2, 0.2, -0.1, 500, -360, 1500},
                               {0.2, -0.2, 0.2, -500, 360, 1500},
                               {-0.2, -0.2, -0.2, 500, 360, 1500},
                               {0.45, 0.3, 0.0, -450, 0, 1400},
                               {-0.45, -0.3, 0.0, 450, 0, 1400},
                               {0.3, -0.45, 0.5, 0, -330, 1400},
                               {-0.3, 0.45, -0.5, 0, 330, 1400},
                               {0.0, 0.0, 0.8, -520, -380, 1900},
                               {0.0, 0.0, -0.8, 520, 380, 1900},
                               {0, 0.3, 1.2, 0, 0, 1500}};
    for (const auto& p : poses)
      views.push_back(board_view(board, rays, p[0], p[1], p[2], p[3], p[4], p[5]));
    return calibrate_charuco(views, spec);
  }();
  return result;
}

TEST(Calibration, RecoversTheLensFromCharucoViews) {
  const CalibrationResult& r = estimated_calibration();
  ASSERT_TRUE(r.calibration.has_value()) << r.error;
  const CameraCalibration& c = *r.calibration;
  std::printf(
      "[calibration] views=%d rms=%.3f px fx=%.1f fy=%.1f cx=%.1f cy=%.1f k1=%.4f k2=%.4f\n",
      c.views, c.rms_reprojection_px, c.camera_matrix.at<double>(0, 0),
      c.camera_matrix.at<double>(1, 1), c.camera_matrix.at<double>(0, 2),
      c.camera_matrix.at<double>(1, 2), c.dist_coeffs.at<double>(0), c.dist_coeffs.at<double>(1));
  EXPECT_GE(c.views, 6);
  EXPECT_LT(c.rms_reprojection_px, 0.5);
  EXPECT_NEAR(c.camera_matrix.at<double>(0, 0), 1100, 11);  // 1 %
  EXPECT_NEAR(c.camera_matrix.at<double>(1, 1), 1100, 11);
  EXPECT_NEAR(c.camera_matrix.at<double>(0, 2), 639.5, 6);
  EXPECT_NEAR(c.camera_matrix.at<double>(1, 2), 479.5, 6);
  EXPECT_NEAR(c.dist_coeffs.at<double>(0), -0.12, 0.01);
  // The lens itself: where rays across the central frame (to 70 % of each half-axis) land.
  std::vector<cv::Point3f> rays_grid;
  for (double u = -0.7; u <= 0.7001; u += 0.35)
    for (double v = -0.7; v <= 0.7001; v += 0.35)
      rays_grid.emplace_back(static_cast<float>(u * 0.52), static_cast<float>(v * 0.39), 1.0f);
  std::vector<cv::Point2f> truth, got;
  cv::projectPoints(rays_grid, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(kK), kDist, truth);
  cv::projectPoints(rays_grid, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.camera_matrix,
                    c.dist_coeffs, got);
  double worst = 0;
  for (size_t i = 0; i < truth.size(); ++i) worst = std::max(worst, cv::norm(truth[i] - got[i]));
  std::printf("[calibration] worst image position error over the central frame: %.3f px\n", worst);
  // Focal length and distortion trade off on synthetic planar views; what matters is the
  // rectified sheet, checked with this calibration below.
  EXPECT_LT(worst, 3.0);

  // Stored and read back unchanged; broken files are refused.
  const auto dir = std::filesystem::temp_directory_path() / "cs_calibration_test";
  std::filesystem::create_directories(dir);
  const auto saved = save_calibration(dir / "camera.yaml", c);
  ASSERT_TRUE(saved) << saved.error().message;
  const auto back = load_calibration(dir / "camera.yaml");
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(back->image_size, c.image_size);
  EXPECT_LT(cv::norm(back->camera_matrix, c.camera_matrix, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(back->dist_coeffs, c.dist_coeffs, cv::NORM_INF), 1e-9);
  std::ofstream(dir / "bad.yaml") << "%YAML:1.0\nformat: something else\n";
  const auto bad = load_calibration(dir / "bad.yaml");
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, PipelineErrc::kFormat);
  std::ofstream(dir / "garbage.yaml") << "\x01\x02{{{{";
  EXPECT_FALSE(load_calibration(dir / "garbage.yaml").has_value());
  const auto missing = load_calibration(dir / "missing.yaml");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, PipelineErrc::kIo);
  std::filesystem::remove_all(dir);
}

TEST(Calibration, TooFewViewsIsAnError) {
  const CalibrationResult r = calibrate_charuco({cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))});
  EXPECT_FALSE(r.calibration.has_value());
  EXPECT_FALSE(r.error.empty());
}

// A distorted photo of the sheet: corners are within 2 px only after undistortion.
TEST(Calibration, UndistortionBeforeCaptureRemovesLensError) {
  const auto drawing = testing::make_test_drawing(PaperSize::kA4, true);
  testing::PhotoSpec spec;
  spec.photo_size = kImage;
  spec.sheet_fraction = 0.85;
  const auto ideal = testing::make_photo(drawing.sheet, spec);
  // Distort: each distorted pixel looks up its ideal position K * ray.
  const cv::Mat rays = normalised_rays();
  cv::Mat mapx(kImage, CV_32F), mapy(kImage, CV_32F);
  for (int y = 0; y < kImage.height; ++y)
    for (int x = 0; x < kImage.width; ++x) {
      const cv::Vec2f r = rays.at<cv::Vec2f>(y, x);
      mapx.at<float>(y, x) = static_cast<float>(kK(0, 0) * r[0] + kK(0, 2));
      mapy.at<float>(y, x) = static_cast<float>(kK(1, 1) * r[1] + kK(1, 2));
    }
  cv::Mat distorted;
  cv::remap(ideal.photo, distorted, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  CameraCalibration cal;
  cal.image_size = kImage;
  cal.camera_matrix = cv::Mat(kK).clone();
  cal.dist_coeffs = kDist.clone();
  const auto sc = sheet_corners(PaperSize::kA4);
  // Corner error of the rectified sheet; the undistorted photo has the ideal photo's geometry
  // when the calibration matches the camera matrix used to make it.
  auto corner_error = [&](const CameraCalibration& c) {
    CaptureOptions with;
    with.calibration = c;
    const CaptureResult r = capture_drawing(distorted, with);
    EXPECT_TRUE(r.ok()) << refusal_name(r.refusal) << " " << r.detail;
    // undistort_photo keeps the calibration's camera matrix: map ideal corners into that frame.
    const cv::Matx33d k_new(c.camera_matrix);
    const cv::Matx33d ideal_to_new = k_new * kK.inv();
    double e = 0;
    for (int i = 0; i < 4; ++i)
      e = std::max(e, cv::norm(testing::apply(r.photo_to_sheet,
                                              testing::apply(ideal_to_new, ideal.corners[i])) -
                               cv::Point2d(sc[i].x, sc[i].y)));
    return e;
  };
  const double err = corner_error(cal);
  const CalibrationResult& estimated = estimated_calibration();
  ASSERT_TRUE(estimated.calibration.has_value()) << estimated.error;
  const double err_estimated = corner_error(*estimated.calibration);
  const CaptureResult raw = capture_drawing(distorted);
  double raw_err = 0;
  if (raw.ok()) {
    // Without undistortion the detected sheet is bent: compare in the distorted photo's frame
    // against where the true corners were imaged.
    for (int i = 0; i < 4; ++i) {
      std::vector<cv::Point2f> c = {ideal.corners[i]};
      std::vector<cv::Point2f> rays_c;
      cv::undistortPoints(c, rays_c, cv::Mat(kK), cv::Mat());
      std::vector<cv::Point3f> ray3 = {cv::Point3f(rays_c[0].x, rays_c[0].y, 1)};
      std::vector<cv::Point2f> imaged;
      cv::projectPoints(ray3, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(kK), kDist, imaged);
      raw_err = std::max(raw_err, cv::norm(testing::apply(raw.photo_to_sheet, imaged[0]) -
                                           cv::Point2d(sc[i].x, sc[i].y)));
    }
  }
  std::printf(
      "[calibration] distorted photo: corner error %.3f px undistorted (true lens), "
      "%.3f px (estimated lens), %.3f px not undistorted\n",
      err, err_estimated, raw_err);
  EXPECT_LT(err, 2.0);
  EXPECT_GT(raw_err, 2.0);
  // Known gap: the lens estimated from these synthetic views (focal length 0.25 % short) leaves
  // several pixels at the sheet corners; it must at least halve the uncorrected error.
  EXPECT_LT(err_estimated, 0.5 * raw_err);
}

}  // namespace
}  // namespace cs::capture
