#include "touch_ui/outline_snapping.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/capture/suggest_outline.h"

namespace cs::ui {
namespace {

std::vector<Point2> resample_closed(const std::vector<Point2>& pts, double spacing, int max_n) {
  const size_t n = pts.size();
  double perimeter = 0;
  for (size_t i = 0; i < n; ++i) perimeter += (pts[(i + 1) % n] - pts[i]).norm();
  const int count = std::clamp(static_cast<int>(std::ceil(perimeter / spacing)), 12, max_n);
  const double step = perimeter / count;
  std::vector<Point2> out;
  out.reserve(static_cast<size_t>(count));
  size_t seg = 0;
  double seg_start = 0;
  for (int k = 0; k < count; ++k) {
    const double s = k * step;
    while (seg + 1 < n && seg_start + (pts[(seg + 1) % n] - pts[seg]).norm() < s) {
      seg_start += (pts[(seg + 1) % n] - pts[seg]).norm();
      ++seg;
    }
    const Point2 a = pts[seg], b = pts[(seg + 1) % n];
    const double len = (b - a).norm();
    const double t = len > 0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
    out.push_back(a + t * (b - a));
  }
  return out;
}

// Circular moving average over +-half samples.
std::vector<Point2> smooth_closed(const std::vector<Point2>& pts, int half) {
  const int n = static_cast<int>(pts.size());
  half = std::min(half, (n - 1) / 2);
  std::vector<Point2> out(pts.size(), Point2::Zero());
  for (int i = 0; i < n; ++i) {
    Point2 sum = Point2::Zero();
    for (int k = -half; k <= half; ++k) sum += pts[static_cast<size_t>(((i + k) % n + n) % n)];
    out[static_cast<size_t>(i)] = sum / (2 * half + 1);
  }
  return out;
}

}  // namespace

OutlineSnapper::OutlineSnapper(const cv::Mat& drawing_bgr8, const std::vector<Point2>& suggested,
                               const SnapOptions& options)
    : options_(options) {
  if (drawing_bgr8.empty() || drawing_bgr8.type() != CV_8UC3) return;
  cv::Mat gray;
  cv::cvtColor(drawing_bgr8, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  // Two kinds of contour: a step between colours (gradient magnitude) and a drawn line (a dark
  // ridge: difference of Gaussians of the darkness). On a drawn line the ridge wins, so the
  // snap lands on the line's centre rather than on one of its two sides.
  cv::Mat smooth, dx, dy, magnitude;
  cv::GaussianBlur(gray, smooth, cv::Size(), options_.blur_sigma_px);
  cv::Sobel(smooth, dx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(smooth, dy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::magnitude(dx, dy, magnitude);
  cv::Mat narrow, wide;
  cv::GaussianBlur(gray, narrow, cv::Size(), 1.0);
  cv::GaussianBlur(gray, wide, cv::Size(), 3.0);
  cv::Mat ridge = wide - narrow;
  ridge = cv::max(ridge, 0.0);  // darker than its surroundings
  // 32 grey levels per pixel (or of ridge depth) count as full strength: felt-tip and crayon
  // lines on paper are far above it, paper grain far below.
  cv::Mat edge_part, ridge_part, feature;
  edge_part = cv::min(magnitude * (1.0 / 32.0), 0.8);
  ridge_part = cv::min(ridge * (1.0 / 32.0), 1.0);
  feature = cv::max(edge_part, ridge_part);
  if (suggested.size() >= 3 && options_.suggestion_weight > 0) {
    cv::Mat line = cv::Mat::zeros(drawing_bgr8.size(), CV_32F);
    std::vector<cv::Point> poly;
    constexpr int kShift = 4;  // sub-pixel vertices
    for (const Point2& p : suggested)
      poly.emplace_back(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                        static_cast<int>(std::lround(p.y() * (1 << kShift))));
    cv::polylines(line, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(1.0), 1,
                  cv::LINE_AA, kShift);
    cv::GaussianBlur(line, line, cv::Size(), 1.0);
    double max_v = 0;
    cv::minMaxLoc(line, nullptr, &max_v);
    if (max_v > 0) feature = cv::max(feature, line * (options_.suggestion_weight / max_v));
  }
  cost_ = 1.0f - feature;
}

OutlineSnapper OutlineSnapper::with_suggestion(const cv::Mat& drawing_bgr8,
                                               const SnapOptions& options) {
  std::vector<Point2> suggested;
  if (!drawing_bgr8.empty() && drawing_bgr8.type() == CV_8UC3) {
    const capture::OutlineSuggestion s = capture::suggest_outline(drawing_bgr8);
    if (s.found)
      for (const cv::Point2d& p : s.outline) suggested.emplace_back(p.x, p.y);
  }
  return OutlineSnapper(drawing_bgr8, suggested, options);
}

double OutlineSnapper::cost_at(double u, double v) const {
  // Image coordinates put pixel (c, r)'s centre at (c + 0.5, r + 0.5).
  const double x = u - 0.5, y = v - 0.5;
  if (!(x >= 0 && y >= 0 && x <= cost_.cols - 1 && y <= cost_.rows - 1)) return 1.0;
  const int x0 = std::min(static_cast<int>(x), cost_.cols - 2 < 0 ? 0 : cost_.cols - 2);
  const int y0 = std::min(static_cast<int>(y), cost_.rows - 2 < 0 ? 0 : cost_.rows - 2);
  const int x1 = std::min(x0 + 1, cost_.cols - 1), y1 = std::min(y0 + 1, cost_.rows - 1);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = cost_.ptr<float>(y0);
  const float* r1 = cost_.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

std::vector<Point2> OutlineSnapper::snap(const std::vector<Point2>& trace) const {
  std::vector<Point2> pts;
  for (const Point2& p : trace)
    if (p.allFinite() && (pts.empty() || (p - pts.back()).norm() > 1e-6)) pts.push_back(p);
  if (cost_.empty() || pts.size() < 3 || !(options_.band_px > 0) ||
      !(options_.offset_step_px > 0) || !(options_.sample_spacing_px > 0))
    return trace;

  const std::vector<Point2> samples =
      resample_closed(pts, options_.sample_spacing_px, std::max(12, options_.max_samples));
  const int n = static_cast<int>(samples.size());
  const int smooth_half = std::max(
      2, static_cast<int>(std::lround(0.5 * options_.band_px / options_.sample_spacing_px)));
  const std::vector<Point2> centre =
      smooth_closed(smooth_closed(samples, smooth_half), smooth_half);

  const int half_k =
      std::max(1, static_cast<int>(std::lround(options_.band_px / options_.offset_step_px)));
  const int K = 2 * half_k + 1;
  const int max_dk = std::max(
      1, static_cast<int>(std::floor(options_.max_offset_change_px / options_.offset_step_px)));
  std::vector<Point2> normal(static_cast<size_t>(n));
  std::vector<float> unary(static_cast<size_t>(n) * K);
  for (int i = 0; i < n; ++i) {
    const Point2 t =
        centre[static_cast<size_t>((i + 1) % n)] - centre[static_cast<size_t>((i + n - 1) % n)];
    const double len = t.norm();
    normal[static_cast<size_t>(i)] = len > 0 ? Point2(-t.y() / len, t.x() / len) : Point2(0, 0);
    for (int k = 0; k < K; ++k) {
      const double s = (k - half_k) * options_.offset_step_px;
      const Point2 p = centre[static_cast<size_t>(i)] + s * normal[static_cast<size_t>(i)];
      // A faint pull to the finger's own line breaks ties on flat paper.
      const double prior = 0.05 * (s / options_.band_px) * (s / options_.band_px);
      unary[static_cast<size_t>(i) * K + k] = static_cast<float>(cost_at(p.x(), p.y()) + prior);
    }
  }
  std::vector<float> pair(static_cast<size_t>(max_dk) + 1);
  for (int d = 0; d <= max_dk; ++d) {
    const double ds = d * options_.offset_step_px;
    pair[static_cast<size_t>(d)] = static_cast<float>(options_.smoothness * ds * ds);
  }

  // Closed chain: an open pass picks the start offset, then a pass with the start fixed and the
  // closing edge paid.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> cost(static_cast<size_t>(K)), next(static_cast<size_t>(K));
  std::vector<int> back(static_cast<size_t>(n) * K, -1);
  auto run = [&](int fixed_start) {
    for (int k = 0; k < K; ++k)
      cost[static_cast<size_t>(k)] =
          fixed_start < 0 || k == fixed_start ? unary[static_cast<size_t>(k)] : kInf;
    for (int i = 1; i < n; ++i) {
      for (int k = 0; k < K; ++k) {
        float best = kInf;
        int arg = -1;
        for (int d = -max_dk; d <= max_dk; ++d) {
          const int j = k + d;
          if (j < 0 || j >= K) continue;
          const float c = cost[static_cast<size_t>(j)] + pair[static_cast<size_t>(std::abs(d))];
          if (c < best) best = c, arg = j;
        }
        next[static_cast<size_t>(k)] = best + unary[static_cast<size_t>(i) * K + k];
        back[static_cast<size_t>(i) * K + k] = arg;
      }
      std::swap(cost, next);
    }
  };
  auto trace_back = [&](int last) {
    std::vector<int> ks(static_cast<size_t>(n));
    ks[static_cast<size_t>(n - 1)] = last;
    for (int i = n - 1; i > 0; --i)
      ks[static_cast<size_t>(i - 1)] =
          back[static_cast<size_t>(i) * K + ks[static_cast<size_t>(i)]];
    return ks;
  };
  run(-1);
  const int open_last = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  const int start = trace_back(open_last)[0];
  run(start);
  int last = -1;
  float best = kInf;
  for (int k = std::max(0, start - max_dk); k <= std::min(K - 1, start + max_dk); ++k) {
    const float c = cost[static_cast<size_t>(k)] + pair[static_cast<size_t>(std::abs(k - start))];
    if (c < best) best = c, last = k;
  }
  if (last < 0) last = open_last;
  const std::vector<int> ks = trace_back(last);

  std::vector<Point2> out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double s = (ks[static_cast<size_t>(i)] - half_k) * options_.offset_step_px;
    out.push_back(centre[static_cast<size_t>(i)] + s * normal[static_cast<size_t>(i)]);
  }
  return out;
}

}  // namespace cs::ui
