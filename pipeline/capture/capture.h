// The capture stage: from a camera still to the rectified, white-balanced drawing, or a refusal.
//
// In: an 8-bit BGR photo and, if the kiosk camera is calibrated, its calibration. Out: the sheet
// rectified edge to edge (landscape, 150 dpi) with the paper white, or one Refusal with a short
// instruction for the child. Steps: undistort, find the sheet (sheet_detection.h), rectify
// (sheet_rectification.h), normalise against the paper (paper_normalisation.h), then check that
// what came out is usable (light, sharpness, something drawn). Never throws.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "pipeline/capture/camera_calibration.h"
#include "pipeline/capture/paper_normalisation.h"
#include "pipeline/capture/sheet_detection.h"
#include "pipeline/capture/suggest_outline.h"

namespace cs::capture {

enum class Refusal {
  kNone,
  kUnreadable,  // the photo file could not be used at all
  kTooDark,
  kNoSheet,
  kSheetCutOff,
  kCornerCovered,
  kTooFar,  // the sheet is too small in the photo for 150 dpi
  kTooBlurred,
  kBlank,          // no drawing found
  kHandOnDrawing,  // something reaches in over the sheet edge, past the corner margins
};

// One short, friendly instruction per refusal, shown to the child as is.
std::string_view refusal_message(Refusal refusal);
// Stable machine name, e.g. "too_dark".
std::string_view refusal_name(Refusal refusal);

struct CaptureOptions {
  std::optional<CameraCalibration> calibration;
  SheetDetectionOptions detection;
  PaperNormalisationOptions normalisation;
  InkMaskOptions ink;
  double min_photo_brightness = 0.03;  // linear luminance of the brightest 1 % of the photo
  double min_paper_level = 0.03;       // linear paper luminance above the flare
  double min_sheet_scale = 0.33;       // photo pixels per output pixel (0.33: 50 dpi)
  double max_blur_sigma_px = 2.6;      // Gaussian blur of edges, output pixels
  double min_ink_fraction = 0.0008;    // of the sheet, for a drawing to be there
  // An object crossing the sheet edge (a hand) may reach this far in (output pixels): enough
  // for fingers holding the corners and edges, not enough to cover the drawing.
  double max_occluder_reach_px = 230;
};

struct CaptureResult {
  Refusal refusal = Refusal::kNone;
  std::string internal_error;  // set when something failed that is not the photo's fault
  std::string detail;          // one technical line for logs
  cv::Mat drawing;             // CV_8UC3, sheet_pixels(paper)
  PaperSize paper = PaperSize::kA4;
  SheetMethod method = SheetMethod::kMarkers;
  std::array<cv::Point2f, 4> photo_corners{};  // in the undistorted photo
  cv::Matx33d photo_to_sheet = cv::Matx33d::eye();
  int markers_found = 0;
  double blur_sigma_px = 0;  // measured, output pixels
  double paper_level = 0;    // linear luminance of the paper in the photo
  double ink_fraction = 0;
  double occluder_reach_px = 0;  // deepest reach of anything crossing the sheet edge
  bool ok() const {
    return refusal == Refusal::kNone && internal_error.empty() && !drawing.empty();
  }
};

CaptureResult capture_drawing(const cv::Mat& photo_bgr8, const CaptureOptions& options = {});

// Edge blur of an 8-bit image: the Gaussian sigma (pixels) of its sharpest strong edges, from
// the ratio of peak gradient to local contrast. nullopt when there are no strong edges.
std::optional<double> estimate_edge_blur(const cv::Mat& bgr8, const cv::Mat& ignore = {});

// How far (output pixels from the nearest sheet edge) ink that continues across the sheet edge
// in the photo reaches into the sheet: a hand or sleeve enters from outside, a drawing stops at
// the paper's edge. 0 when nothing crosses the edge.
double occluder_reach(const cv::Mat& photo_bgr8, const cv::Matx33d& photo_to_sheet,
                      const cv::Mat& ink);

}  // namespace cs::capture
