#include "pipeline/capture/suggest_eyes.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "pipeline/capture/colour.h"

namespace cs::capture {

namespace {

struct Blob {
  int kind;  // 0 dark dot, 1 light hole
  cv::Point2d centre;
  double area;
  double radius;
};

void collect(const cv::Mat& candidates, int kind, double char_area, const EyeOptions& o,
             std::vector<Blob>& out) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(candidates.clone(), contours, hierarchy, cv::RETR_EXTERNAL,
                   cv::CHAIN_APPROX_NONE);
  for (const auto& c : contours) {
    // Pixel count of the filled blob (a pupil inside an eye white doesn't make a hole).
    cv::Mat filled = cv::Mat::zeros(candidates.size(), CV_8U);
    const cv::Rect box = cv::boundingRect(c);
    const double box_area = static_cast<double>(box.area());
    if (box_area < o.min_area_fraction * char_area * 0.5 ||
        box_area > o.max_area_fraction * char_area * 4)
      continue;
    cv::drawContours(filled(box), std::vector<std::vector<cv::Point>>{c}, 0, cv::Scalar(255),
                     cv::FILLED, cv::LINE_8, cv::noArray(), 0, -box.tl());
    const cv::Moments m = cv::moments(filled(box), true);
    const double area = m.m00;
    if (area < std::max(6.0, o.min_area_fraction * char_area) ||
        area > o.max_area_fraction * char_area)
      continue;
    std::vector<cv::Point> hull;
    cv::convexHull(c, hull);
    const double hull_area = cv::contourArea(hull) + 0.5 * cv::arcLength(hull, true) + 1.0;
    if (area / hull_area < o.min_solidity) continue;
    const cv::RotatedRect rr = cv::minAreaRect(c);
    const double lo = std::max(1.0f, std::min(rr.size.width, rr.size.height)) + 1.0;
    const double hi = std::max(rr.size.width, rr.size.height) + 1.0;
    if (hi / lo > o.max_elongation) continue;
    // +0.5: pixel centres to annotation coordinates.
    out.push_back({kind, cv::Point2d(box.x + m.m10 / area + 0.5, box.y + m.m01 / area + 0.5), area,
                   std::sqrt(area / std::numbers::pi)});
  }
}

}  // namespace

std::optional<EyePair> suggest_eye_pair(const cv::Mat& bgr, const cv::Mat& character,
                                        const cv::Mat& ink, const EyeOptions& o) {
  if (bgr.empty() || character.empty() || character.size() != bgr.size()) return std::nullopt;
  const double char_area = cv::countNonZero(character);
  if (char_area < 100) return std::nullopt;
  const cv::Rect char_box = cv::boundingRect(character);

  cv::Mat inside;
  cv::erode(character, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  const cv::Mat lab = lab_image(bgr);
  std::vector<cv::Mat> ch;
  cv::split(lab, ch);
  cv::Mat dark = (ch[0] < o.dark_lightness) & inside;
  cv::Mat light = (ink == 0) & inside;
  cv::morphologyEx(light, light, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));

  std::vector<Blob> blobs;
  collect(dark, 0, char_area, o, blobs);
  collect(light, 1, char_area, o, blobs);

  std::optional<EyePair> best;
  const double max_tilt = o.max_tilt_deg * std::numbers::pi / 180.0;
  for (size_t i = 0; i < blobs.size(); ++i)
    for (size_t j = i + 1; j < blobs.size(); ++j) {
      const Blob& a = blobs[i];
      const Blob& b = blobs[j];
      if (a.kind != b.kind) continue;
      const double ratio = std::max(a.area, b.area) / std::min(a.area, b.area);
      if (ratio > o.max_area_ratio) continue;
      const cv::Point2d d = b.centre - a.centre;
      const double dist = cv::norm(d);
      const double r = 0.5 * (a.radius + b.radius);
      if (dist < o.min_gap_radii * r || dist > o.max_gap_fraction * char_box.width) continue;
      const double tilt = std::atan2(std::abs(d.y), std::abs(d.x));
      if (tilt > max_tilt) continue;
      // Similar sizes, level, and larger blobs (eyes over nostrils and freckles).
      const double score = (1.0 - std::log(ratio) / std::log(o.max_area_ratio)) +
                           (1.0 - tilt / max_tilt) + 0.5 * std::log1p(r);
      if (!best || score > best->score) {
        EyePair p;
        p.first = a.centre.x <= b.centre.x ? a.centre : b.centre;
        p.second = a.centre.x <= b.centre.x ? b.centre : a.centre;
        p.radius_px = r;
        p.score = score;
        best = p;
      }
    }
  return best;
}

}  // namespace cs::capture
