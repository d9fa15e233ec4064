#include "tests/touch_ui/touch_ui_test_util.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace cs::ui::test {
void draw_ellipse(cv::Mat& img, const DrawnEllipse& e, const cv::Scalar& fill) {
  constexpr int kShift = 4;
  const cv::Point c(static_cast<int>(std::lround(e.centre.x() * 16 - 8)),
                    static_cast<int>(std::lround(e.centre.y() * 16 - 8)));
  const cv::Size axes(static_cast<int>(std::lround(e.axes.x() * 16)),
                      static_cast<int>(std::lround(e.axes.y() * 16)));
  cv::ellipse(img, c, axes, 0, 0, 360, fill, cv::FILLED, cv::LINE_AA, kShift);
  cv::ellipse(img, c, axes, 0, 0, 360, cv::Scalar(25, 25, 25), 3, cv::LINE_AA, kShift);
}

CreatureDrawing make_creature_drawing() {
  CreatureDrawing d;
  d.bgr = cv::Mat(600, 800, CV_8UC3, cv::Scalar(245, 248, 250));
  draw_ellipse(d.bgr, d.leg, cv::Scalar(60, 160, 230));
  draw_ellipse(d.bgr, d.body, cv::Scalar(80, 180, 90));
  draw_ellipse(d.bgr, d.head, cv::Scalar(90, 200, 240));
  for (const Point2& eye : {d.eye_left, d.eye_right})
    cv::circle(d.bgr, cv::Point(static_cast<int>(eye.x()), static_cast<int>(eye.y())), 9,
               cv::Scalar(20, 20, 20), cv::FILLED, cv::LINE_AA);
  return d;
}

std::vector<Point2> ellipse_trace(const DrawnEllipse& e, int count, double wobble_px, double scale,
                                  double phase, int waves) {
  std::vector<Point2> out;
  for (int k = 0; k < count; ++k) {
    const double t = phase - 2 * M_PI * k / count;  // v down: decreasing angle is CCW on screen
    const double r = wobble_px * std::sin(waves * t);
    const Point2 dir(std::cos(t), std::sin(t));
    const Point2 on(e.centre.x() + scale * e.axes.x() * dir.x(),
                    e.centre.y() + scale * e.axes.y() * dir.y());
    // Outward normal of the ellipse at t.
    Point2 n(std::cos(t) / e.axes.x(), std::sin(t) / e.axes.y());
    n.normalize();
    out.push_back(on + r * n);
  }
  return out;
}

double distance_to_ellipse(const DrawnEllipse& e, const Point2& p) {
  double best = std::numeric_limits<double>::infinity();
  double best_t = 0;
  constexpr int kCoarse = 4096;
  for (int k = 0; k < kCoarse; ++k) {
    const double t = 2 * M_PI * k / kCoarse;
    const Point2 q(e.centre.x() + e.axes.x() * std::cos(t),
                   e.centre.y() + e.axes.y() * std::sin(t));
    const double d = (q - p).norm();
    if (d < best) best = d, best_t = t;
  }
  for (int k = -100; k <= 100; ++k) {  // refine around the best coarse sample
    const double t = best_t + k * (2 * M_PI / kCoarse) / 100;
    const Point2 q(e.centre.x() + e.axes.x() * std::cos(t),
                   e.centre.y() + e.axes.y() * std::sin(t));
    best = std::min(best, (q - p).norm());
  }
  return best;
}

}  // namespace cs::ui::test
