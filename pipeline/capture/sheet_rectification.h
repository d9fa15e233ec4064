// Warping the sheet to its fixed output size.
//
// In: the photo (8-bit BGR) and the photo -> sheet homography of sheet_detection.h. Out: the whole
// sheet edge to edge, landscape, 150 dpi (A4 1754 x 1240, Letter 1650 x 1275), 8-bit BGR. Photos
// that show the sheet larger than the output are low-passed first so fine texture doesn't alias.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/capture/template_sheet.h"

namespace cs::capture {

struct RectificationOptions {
  int interpolation = 1;  // cv::INTER_LINEAR
};

// Output pixels per photo pixel at the sheet's centre (the homography's local scale there).
double sheet_scale(const cv::Matx33d& photo_to_sheet, PaperSize paper);

cv::Mat rectify_sheet(const cv::Mat& photo_bgr8, const cv::Matx33d& photo_to_sheet, PaperSize paper,
                      const RectificationOptions& options = {});

}  // namespace cs::capture
