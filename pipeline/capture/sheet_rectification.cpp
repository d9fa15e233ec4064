#include "pipeline/capture/sheet_rectification.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace cs::capture {

double sheet_scale(const cv::Matx33d& photo_to_sheet, PaperSize paper) {
  // Map a small square at the sheet centre back to the photo and compare areas.
  const cv::Size s = sheet_pixels(paper);
  const cv::Matx33d inv = photo_to_sheet.inv();
  auto map = [&](double x, double y) {
    const cv::Vec3d q = inv * cv::Vec3d(x, y, 1);
    return cv::Point2d(q[0] / q[2], q[1] / q[2]);
  };
  const double cx = s.width / 2.0, cy = s.height / 2.0, d = 50;
  const cv::Point2d a = map(cx - d, cy - d), b = map(cx + d, cy - d), c = map(cx - d, cy + d);
  const cv::Point2d u = b - a, v = c - a;
  const double photo_area = std::abs(u.x * v.y - u.y * v.x);
  if (!(photo_area > 0)) return 0;
  return std::sqrt(4 * d * d / photo_area);
}

cv::Mat rectify_sheet(const cv::Mat& photo, const cv::Matx33d& photo_to_sheet, PaperSize paper,
                      const RectificationOptions& options) {
  const double scale = sheet_scale(photo_to_sheet, paper);
  cv::Mat src = photo;
  if (scale > 0 && scale < 0.8) {
    cv::GaussianBlur(photo, src, cv::Size(0, 0), 0.45 / scale);
  }
  cv::Mat out;
  cv::warpPerspective(src, out, cv::Mat(photo_to_sheet), sheet_pixels(paper), options.interpolation,
                      cv::BORDER_REPLICATE);
  return out;
}

}  // namespace cs::capture
