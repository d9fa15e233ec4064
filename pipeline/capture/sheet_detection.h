// Finding the drawing sheet in an (undistorted) camera photo.
//
// In: an 8-bit BGR photo. Out: the sheet's four corners in photo pixels (OpenCV convention,
// clockwise from the printed top-left, so a rotated or upside-down sheet comes out upright), its
// paper size, and the homography from photo pixels to the rectified 150 dpi sheet.
//
// First the template's corner markers: three of the four fix the sheet (a finger may cover one).
// Without them, the paper itself: the largest bright quadrilateral on a darker background, its
// edges refined to sub-pixel accuracy, with one cut-off corner recovered from the four sides.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>

#include "pipeline/capture/template_sheet.h"

namespace cs::capture {

struct SheetDetectionOptions {
  int min_markers = 3;                    // of one sheet's four, for the marker method
  double marker_inlier_px = 3.0;          // RANSAC threshold of the marker homography
  int marker_work_size = 2000;            // markers are searched at most this large (longest side)
  int quad_work_size = 1000;              // the paper outline is searched at this size
  double min_sheet_area_fraction = 0.05;  // smaller bright regions are not the sheet
  double frame_tolerance_fraction = 0.002;  // sheet corners may lie this far outside the frame
  double min_covered_fill = 0.85;           // paper area / quad area for a recovered corner
};

enum class SheetStatus {
  kFound,
  kNoSheet,        // nothing like a sheet in view
  kCutOff,         // part of the sheet lies outside the photo
  kCornerCovered,  // the sheet is in view but its corners can't be made out
};

enum class SheetMethod { kMarkers, kPaperOutline };

struct SheetDetection {
  SheetStatus status = SheetStatus::kNoSheet;
  SheetMethod method = SheetMethod::kMarkers;
  PaperSize paper = PaperSize::kA4;
  std::array<cv::Point2f, 4> corners{};  // photo pixels: sheet TL, TR, BR, BL as printed
  cv::Matx33d photo_to_sheet = cv::Matx33d::eye();
  int markers_found = 0;     // template markers seen (of the chosen paper size)
  double marker_rms_px = 0;  // marker corner residual of the homography, photo pixels
  std::string detail;        // one line for logs
};

SheetDetection detect_sheet(const cv::Mat& photo_bgr8, const SheetDetectionOptions& options = {});

}  // namespace cs::capture
