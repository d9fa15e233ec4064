#include "pipeline/capture/camera_calibration.h"

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>
#include <cmath>
#include <system_error>

namespace cs::capture {

namespace {
cv::Ptr<cv::aruco::CharucoBoard> make_board(const CharucoBoardSpec& spec) {
  return cv::aruco::CharucoBoard::create(
      spec.squares_x, spec.squares_y, spec.square_mm, spec.marker_mm,
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100));
}
}  // namespace

cv::Mat render_charuco_board(const CharucoBoardSpec& spec, int pixels_per_square,
                             int margin_pixels) {
  const auto board = make_board(spec);
  cv::Mat img;
  board->draw(cv::Size(spec.squares_x * pixels_per_square + 2 * margin_pixels,
                       spec.squares_y * pixels_per_square + 2 * margin_pixels),
              img, margin_pixels, 1);
  return img;
}

CalibrationResult calibrate_charuco(const std::vector<cv::Mat>& views, const CharucoBoardSpec& spec,
                                    const CalibrationOptions& options) {
  CalibrationResult result;
  try {
    const auto board = make_board(spec);
    const auto params = cv::aruco::DetectorParameters::create();
    std::vector<cv::Mat> all_corners, all_ids;
    cv::Size size;
    for (const cv::Mat& view : views) {
      if (view.empty()) continue;
      if (size.empty()) size = view.size();
      if (view.size() != size) {
        result.error = "calibration views differ in size";
        return result;
      }
      cv::Mat gray;
      if (view.channels() == 3)
        cv::cvtColor(view, gray, cv::COLOR_BGR2GRAY);
      else
        gray = view;
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> marker_ids;
      cv::aruco::detectMarkers(gray, board->dictionary, marker_corners, marker_ids, params);
      if (marker_ids.size() < 4) continue;
      cv::Mat corners, ids;
      const int n = cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, board,
                                                         corners, ids);
      if (n < options.min_corners_per_view) continue;
      if (cv::aruco::testCharucoCornersCollinear(board, ids)) continue;
      all_corners.push_back(corners);
      all_ids.push_back(ids);
    }
    result.views_used = static_cast<int>(all_corners.size());
    if (result.views_used < options.min_views) {
      result.error = "the board was found in " + std::to_string(result.views_used) +
                     " views; at least " + std::to_string(options.min_views) + " are needed";
      return result;
    }
    CameraCalibration cal;
    cal.image_size = size;
    cal.camera_matrix = cv::Mat::eye(3, 3, CV_64F);
    cal.dist_coeffs = cv::Mat::zeros(1, 5, CV_64F);
    cal.rms_reprojection_px = cv::aruco::calibrateCameraCharuco(
        all_corners, all_ids, board, size, cal.camera_matrix, cal.dist_coeffs, cv::noArray(),
        cv::noArray(), options.flags);
    cal.views = result.views_used;
    if (!std::isfinite(cal.rms_reprojection_px)) {
      result.error = "calibration did not converge";
      return result;
    }
    result.calibration = cal;
  } catch (const std::exception& e) {
    result.error = std::string("calibration failed: ") + e.what();
  }
  return result;
}

PipelineExpected<void> save_calibration(const std::filesystem::path& file,
                                        const CameraCalibration& cal) {
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string tmp_name(".");
  tmp_name += file.filename().string();
  tmp_name += ".tmp";
  tmp_name += std::to_string(getpid());
  const std::filesystem::path tmp = file.parent_path() / tmp_name;
  try {
    {
      cv::FileStorage fs(tmp.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
      if (!fs.isOpened()) return pipeline_error(PipelineErrc::kIo, "cannot write " + tmp.string());
      fs << "format"
         << "creatureshop.camera_calibration";
      fs << "version" << 1;
      fs << "image_width" << cal.image_size.width;
      fs << "image_height" << cal.image_size.height;
      fs << "camera_matrix" << cal.camera_matrix;
      fs << "dist_coeffs" << cal.dist_coeffs;
      fs << "rms_reprojection_px" << cal.rms_reprojection_px;
      fs << "views" << cal.views;
    }
    std::filesystem::rename(tmp, file);
    return {};
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return pipeline_error(PipelineErrc::kIo, e.what());
  }
}

PipelineExpected<CameraCalibration> load_calibration(const std::filesystem::path& file) {
  auto fail = [&](const std::string& why, PipelineErrc code = PipelineErrc::kFormat) {
    return pipeline_error(code, file.string() + ": " + why);
  };
  try {
    cv::FileStorage fs(file.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return fail("cannot be read", PipelineErrc::kIo);
    if (static_cast<std::string>(fs["format"]) != "creatureshop.camera_calibration")
      return fail("not a camera calibration file");
    if (static_cast<int>(fs["version"]) != 1) return fail("unsupported version");
    CameraCalibration cal;
    cal.image_size =
        cv::Size(static_cast<int>(fs["image_width"]), static_cast<int>(fs["image_height"]));
    fs["camera_matrix"] >> cal.camera_matrix;
    fs["dist_coeffs"] >> cal.dist_coeffs;
    cal.rms_reprojection_px = static_cast<double>(fs["rms_reprojection_px"]);
    cal.views = static_cast<int>(fs["views"]);
    if (cal.image_size.width <= 0 || cal.image_size.height <= 0) return fail("bad image size");
    if (cal.camera_matrix.size() != cv::Size(3, 3) || cal.camera_matrix.type() != CV_64F)
      return fail("camera_matrix must be 3x3");
    if (cal.dist_coeffs.total() < 4 || cal.dist_coeffs.type() != CV_64F)
      return fail("dist_coeffs must have at least 4 values");
    if (!cv::checkRange(cal.camera_matrix) || !cv::checkRange(cal.dist_coeffs))
      return fail("non-finite values");
    if (cal.camera_matrix.at<double>(0, 0) <= 0 || cal.camera_matrix.at<double>(1, 1) <= 0)
      return fail("focal lengths must be positive");
    return cal;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

cv::Mat undistort_photo(const cv::Mat& photo, const CameraCalibration& cal) {
  if (photo.empty() || cal.camera_matrix.empty()) return photo;
  const double sx = static_cast<double>(photo.cols) / cal.image_size.width;
  const double sy = static_cast<double>(photo.rows) / cal.image_size.height;
  if (std::abs(sx - sy) > 0.01 * sx) return photo;
  cv::Mat k = cal.camera_matrix.clone();
  // Pixel centres: x' + 0.5 = s (x + 0.5).
  k.at<double>(0, 0) *= sx;
  k.at<double>(1, 1) *= sy;
  k.at<double>(0, 2) = sx * (k.at<double>(0, 2) + 0.5) - 0.5;
  k.at<double>(1, 2) = sy * (k.at<double>(1, 2) + 0.5) - 0.5;
  cv::Mat out;
  cv::undistort(photo, out, k, cal.dist_coeffs, k);
  return out;
}

}  // namespace cs::capture
