// Camera calibration from views of a ChArUco board, its storage, and undistortion of stills.
//
// In: photos (8-bit BGR or gray) of the calibration board, all the same size. Out: the pinhole
// camera matrix and distortion coefficients (OpenCV model k1 k2 p1 p2 k3) for that image size,
// stored as OpenCV FileStorage YAML in the kiosk's configuration folder. Every still is
// undistorted with it before the sheet is searched.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/core/error.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cs::capture {

// The board printed for calibration. Its markers come from a different dictionary than the
// template sheet's, so neither is ever mistaken for the other.
struct CharucoBoardSpec {
  int squares_x = 9;
  int squares_y = 6;
  float square_mm = 28.0f;
  float marker_mm = 20.0f;
};

// The board as an image, `pixels_per_square` pixels per chessboard square, with a white margin.
cv::Mat render_charuco_board(const CharucoBoardSpec& spec, int pixels_per_square,
                             int margin_pixels);

struct CameraCalibration {
  cv::Size image_size;    // the size the calibration was made at
  cv::Mat camera_matrix;  // 3x3 CV_64F
  cv::Mat dist_coeffs;    // 1x5 CV_64F
  double rms_reprojection_px = 0;
  int views = 0;
};

struct CalibrationOptions {
  int min_corners_per_view = 12;  // views with fewer interpolated corners are skipped
  int min_views = 4;
  // cv::calibrateCamera flags. k3 is fixed at 0: kiosk lenses are ordinary, and a free k3 lets
  // the fit bend the frame's corners where the board rarely reaches.
  int flags = 128;  // cv::CALIB_FIX_K3
};

struct CalibrationResult {
  std::optional<CameraCalibration> calibration;
  std::string error;  // set when calibration is empty
  int views_used = 0;
};

// Detects the board in every view, interpolates its chessboard corners and calibrates with
// cv::aruco::calibrateCameraCharuco. Never throws.
CalibrationResult calibrate_charuco(const std::vector<cv::Mat>& views,
                                    const CharucoBoardSpec& spec = {},
                                    const CalibrationOptions& options = {});

// YAML via cv::FileStorage, written to a temporary file and renamed into place. Errors: kIo
// (cannot be written or read), kFormat (not a calibration this version understands).
PipelineExpected<void> save_calibration(const std::filesystem::path& file,
                                        const CameraCalibration& calibration);
PipelineExpected<CameraCalibration> load_calibration(const std::filesystem::path& file);

// Removes lens distortion. A photo of another size than the calibration's (same aspect) uses
// the camera matrix scaled to it. Returns the input unchanged when the aspect differs.
cv::Mat undistort_photo(const cv::Mat& photo, const CameraCalibration& calibration);

}  // namespace cs::capture
