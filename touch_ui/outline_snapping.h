// Snapping a finger trace to the drawing's contours and to the suggested outline (issue #5).
//
// In: the drawing (8-bit BGR) and a closed finger trace in image px (sloppy, within a finger's
// width of the intended contour). Out: a closed polyline in image px that follows the
// strongest contour inside a band around the trace: a dynamic programme over offsets along the
// trace's normals, minimising edge cost plus a smoothness term (livewire-like, but constrained
// to the band, so it cannot leave the child's intent). The suggested outline (pipeline/capture
// suggest_outline), drawn into the cost, pulls the trace onto it where the trace runs near it.
// Deterministic.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "pipeline/io/annotations.h"

namespace cs::ui {

struct SnapOptions {
  double band_px = 30.0;  // half-width of the search band (half a finger, image px)
  double sample_spacing_px = 2.0;
  double offset_step_px = 0.5;
  double smoothness = 0.02;           // cost per px^2 of offset change between neighbouring samples
  double max_offset_change_px = 1.5;  // between neighbouring samples
  double suggestion_weight = 0.6;     // strength of the suggested outline relative to edges
  double blur_sigma_px = 1.2;
  int max_samples = 4000;
};

class OutlineSnapper {
 public:
  // Precomputes the edge cost of the drawing. `suggested` (image px, closed) may be empty.
  OutlineSnapper(const cv::Mat& drawing_bgr8, const std::vector<Point2>& suggested = {},
                 const SnapOptions& options = {});
  // The suggested outline of pipeline/capture computed from the drawing itself.
  static OutlineSnapper with_suggestion(const cv::Mat& drawing_bgr8,
                                        const SnapOptions& options = {});

  void set_band_px(double band_px) { options_.band_px = band_px; }
  const SnapOptions& options() const { return options_; }
  // Closed trace in, closed snapped polyline out (no repeated first point). A trace with
  // fewer than 3 distinct points, or an empty drawing, comes back unchanged.
  std::vector<Point2> snap(const std::vector<Point2>& trace) const;
  const cv::Mat& cost() const { return cost_; }  // CV_32F, 0 on strong contours, 1 on flat paper

 private:
  double cost_at(double u, double v) const;
  cv::Mat cost_;
  SnapOptions options_;
};

}  // namespace cs::ui
