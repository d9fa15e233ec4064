#include "pipeline/capture/suggest_outline.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

#include "pipeline/capture/colour.h"
#include "pipeline/capture/paper_normalisation.h"
#include "pipeline/capture/template_sheet.h"
#include "pipeline/core/polygon.h"

namespace cs::capture {

namespace {

// The template's markers are present when their squares are mostly dark.
std::optional<PaperSize> template_markers_present(const cv::Mat& bgr) {
  const auto paper = paper_of_size(bgr.size());
  if (!paper) return std::nullopt;
  int dark_markers = 0;
  for (int c = 0; c < 4; ++c) {
    cv::Mat gray;
    cv::cvtColor(bgr(marker_rect(*paper, static_cast<SheetCorner>(c), -4)), gray,
                 cv::COLOR_BGR2GRAY);
    if (cv::mean(gray)[0] < 140) ++dark_markers;
  }
  return dark_markers >= 2 ? paper : std::nullopt;
}

cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

void fill_holes(cv::Mat& mask) {
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(128));
  cv::Mat holes = padded(cv::Rect(1, 1, mask.cols, mask.rows)) == 0;
  mask.setTo(255, holes);
}

cv::Mat largest_component(const cv::Mat& mask, double* area) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int a = stats.at<int>(i, cv::CC_STAT_AREA);
    if (a > best_area) {
      best_area = a;
      best = i;
    }
  }
  *area = best_area;
  if (best == 0) return cv::Mat::zeros(mask.size(), CV_8U);
  return labels == best;
}

bool valid_outline(const std::vector<cv::Point2d>& pts, int max_points) {
  if (pts.size() < 3 || static_cast<int>(pts.size()) > max_points) return false;
  cs::polygon::Polygon poly;
  poly.reserve(pts.size());
  for (const auto& p : pts) poly.emplace_back(p.x, p.y);
  if (std::abs(cs::polygon::signed_area(poly)) < 16.0) return false;
  return !cs::polygon::find_self_intersection(poly).has_value();
}

}  // namespace

cv::Mat ink_mask(const cv::Mat& bgr, const InkMaskOptions& o) {
  CV_Assert(bgr.type() == CV_8UC3 && !bgr.empty());
  const auto markers = o.ignore_template_markers ? template_markers_present(bgr) : std::nullopt;
  cv::Mat clean = o.normalise ? normalise_against_paper(bgr, markers).image : bgr;
  const cv::Mat lab = lab_image(clean);
  cv::Mat ink(bgr.size(), CV_8U);
  const float thr2 = static_cast<float>(o.min_delta_e * o.min_delta_e);
  for (int y = 0; y < lab.rows; ++y) {
    const auto* p = lab.ptr<cv::Vec3f>(y);
    auto* m = ink.ptr<uchar>(y);
    for (int x = 0; x < lab.cols; ++x) {
      const float dl = p[x][0] - 100.0f;
      m[x] = (dl * dl + p[x][1] * p[x][1] + p[x][2] * p[x][2]) > thr2 ? 255 : 0;
    }
  }
  cv::medianBlur(ink, ink, 3);  // single-pixel noise is not ink
  const int band = static_cast<int>(std::lround(o.border_fraction * std::max(bgr.cols, bgr.rows)));
  if (band > 0) {
    ink.rowRange(0, std::min(band, ink.rows)).setTo(0);
    ink.rowRange(std::max(0, ink.rows - band), ink.rows).setTo(0);
    ink.colRange(0, std::min(band, ink.cols)).setTo(0);
    ink.colRange(std::max(0, ink.cols - band), ink.cols).setTo(0);
  }
  if (markers)
    for (int c = 0; c < 4; ++c)
      cv::rectangle(ink, marker_rect(*markers, static_cast<SheetCorner>(c), 10), cv::Scalar(0),
                    cv::FILLED);
  return ink;
}

OutlineSuggestion suggest_outline(const cv::Mat& bgr, const OutlineOptions& o) {
  OutlineSuggestion s;
  s.ink = ink_mask(bgr, o.ink);
  const double diag = std::hypot(static_cast<double>(bgr.cols), bgr.rows);
  const int close_r = std::max(2, static_cast<int>(std::lround(o.close_fraction * diag)));
  cv::Mat mask;
  cv::morphologyEx(s.ink, mask, cv::MORPH_CLOSE, disk(close_r));
  fill_holes(mask);
  // Break hair-thin bridges so the outline stays a simple polygon.
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(2));
  double area = 0;
  mask = largest_component(mask, &area);
  if (area < o.min_area_fraction * bgr.cols * bgr.rows) return s;
  s.character_mask = mask;
  s.area_px = area;

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return s;
  const auto& contour = *std::max_element(
      contours.begin(), contours.end(),
      [](const auto& a, const auto& b) { return cv::contourArea(a) < cv::contourArea(b); });
  auto to_image = [&](const std::vector<cv::Point>& pts) {
    std::vector<cv::Point2d> out;
    out.reserve(pts.size());
    for (const auto& p : pts)
      out.emplace_back(std::clamp(p.x + 0.5, 0.0, static_cast<double>(bgr.cols)),
                       std::clamp(p.y + 0.5, 0.0, static_cast<double>(bgr.rows)));
    return out;
  };
  double eps = o.simplify_px;
  for (int attempt = 0; attempt < 12; ++attempt, eps *= 1.5) {
    std::vector<cv::Point> approx;
    cv::approxPolyDP(contour, approx, eps, true);
    const auto pts = to_image(approx);
    if (valid_outline(pts, o.max_points)) {
      s.outline = pts;
      s.found = true;
      return s;
    }
  }
  // Douglas-Peucker kept crossing itself: the convex hull is always simple.
  std::vector<cv::Point> hull;
  cv::convexHull(contour, hull);
  const auto pts = to_image(hull);
  if (valid_outline(pts, o.max_points)) {
    s.outline = pts;
    s.found = true;
  }
  return s;
}

}  // namespace cs::capture
