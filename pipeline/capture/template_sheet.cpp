#include "pipeline/capture/template_sheet.h"

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

namespace cs::capture {

cv::Size sheet_pixels(PaperSize paper) {
  // 297 x 210 mm and 11 x 8.5 in at 150 dpi, rounded to whole pixels.
  return paper == PaperSize::kA4 ? cv::Size(1754, 1240) : cv::Size(1650, 1275);
}

double sheet_aspect(PaperSize paper) {
  return paper == PaperSize::kA4 ? 297.0 / 210.0 : 11.0 / 8.5;
}

std::string_view paper_name(PaperSize paper) { return paper == PaperSize::kA4 ? "A4" : "Letter"; }

std::optional<PaperSize> paper_of_size(cv::Size size) {
  for (PaperSize p : {PaperSize::kA4, PaperSize::kLetter})
    if (sheet_pixels(p) == size) return p;
  return std::nullopt;
}

int marker_id(PaperSize paper, SheetCorner corner) {
  return (paper == PaperSize::kA4 ? 0 : 4) + static_cast<int>(corner);
}

std::optional<std::pair<PaperSize, SheetCorner>> marker_role(int id) {
  if (id < 0 || id > 7) return std::nullopt;
  return std::make_pair(id < 4 ? PaperSize::kA4 : PaperSize::kLetter,
                        static_cast<SheetCorner>(id % 4));
}

cv::Rect marker_rect(PaperSize paper, SheetCorner corner, int pad, const TemplateLayout& layout) {
  const cv::Size size = sheet_pixels(paper);
  const int s = layout.marker_pixels, m = layout.margin_pixels;
  const bool right = corner == SheetCorner::kTopRight || corner == SheetCorner::kBottomRight;
  const bool bottom = corner == SheetCorner::kBottomLeft || corner == SheetCorner::kBottomRight;
  const int x = right ? size.width - m - s : m;
  const int y = bottom ? size.height - m - s : m;
  return cv::Rect(x - pad, y - pad, s + 2 * pad, s + 2 * pad);
}

std::array<cv::Point2f, 4> marker_corners(PaperSize paper, SheetCorner corner,
                                          const TemplateLayout& layout) {
  const cv::Rect r = marker_rect(paper, corner, 0, layout);
  // Pixel edges sit half a pixel before/after the first/last pixel centre.
  const float x0 = r.x - 0.5f, y0 = r.y - 0.5f;
  const float x1 = r.x + r.width - 0.5f, y1 = r.y + r.height - 0.5f;
  return {cv::Point2f(x0, y0), cv::Point2f(x1, y0), cv::Point2f(x1, y1), cv::Point2f(x0, y1)};
}

std::array<cv::Point2f, 4> sheet_corners(PaperSize paper) {
  const cv::Size s = sheet_pixels(paper);
  const float w = s.width - 0.5f, h = s.height - 0.5f;
  return {cv::Point2f(-0.5f, -0.5f), cv::Point2f(w, -0.5f), cv::Point2f(w, h),
          cv::Point2f(-0.5f, h)};
}

cv::Mat render_template_sheet(PaperSize paper, const TemplateLayout& layout) {
  cv::Mat sheet(sheet_pixels(paper), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  for (int c = 0; c < 4; ++c) {
    const auto corner = static_cast<SheetCorner>(c);
    cv::Mat marker;
    cv::aruco::drawMarker(dictionary, marker_id(paper, corner), layout.marker_pixels, marker, 1);
    cv::Mat marker_bgr;
    cv::cvtColor(marker, marker_bgr, cv::COLOR_GRAY2BGR);
    marker_bgr.copyTo(sheet(marker_rect(paper, corner, 0, layout)));
  }
  return sheet;
}

}  // namespace cs::capture
