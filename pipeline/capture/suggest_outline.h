// Suggested outline: the drawn character segmented from the paper.
//
// In: a rectified drawing (8-bit BGR; the paper need not be perfectly white, it is normalised
// first). Out: the ink mask (everything that differs in colour or lightness from the paper), the
// character mask (ink strokes closed, holes filled, largest connected piece) and its outline as a
// simple polygon in annotation image coordinates (u right, v down, origin at the top-left corner
// of the top-left pixel), at most `max_points` points, every point inside the image.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace cs::capture {

struct InkMaskOptions {
  double min_delta_e = 16.0;            // CIE76 distance from the paper white that counts as ink
  double border_fraction = 0.006;       // a band along the sheet edge is ignored (edge spill)
  bool ignore_template_markers = true;  // on template-sized images, the marker squares
  bool normalise = true;                // run the paper normalisation first
};

// CV_8U, 255 = ink.
cv::Mat ink_mask(const cv::Mat& drawing_bgr8, const InkMaskOptions& options = {});

struct OutlineOptions {
  InkMaskOptions ink;
  double close_fraction = 0.008;     // closing radius as a fraction of the image diagonal
  double min_area_fraction = 0.002;  // of the image, for a character to count as found
  double simplify_px = 1.0;          // Douglas-Peucker tolerance, raised until valid
  int max_points = 4096;
};

struct OutlineSuggestion {
  bool found = false;
  std::vector<cv::Point2d> outline;  // annotation image coordinates
  cv::Mat character_mask;            // CV_8U 255 inside the character, image size
  cv::Mat ink;                       // CV_8U ink mask used
  double area_px = 0;
};

OutlineSuggestion suggest_outline(const cv::Mat& drawing_bgr8, const OutlineOptions& options = {});

}  // namespace cs::capture
