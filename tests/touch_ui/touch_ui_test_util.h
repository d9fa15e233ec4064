// Generated drawings and traces for the touch_ui core tests.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "pipeline/io/annotations.h"

namespace cs::ui::test {

struct DrawnEllipse {
  Point2 centre;
  Point2 axes;  // semi-axes along u and v, image px
};

// A child's drawing, 800 x 600: a body ellipse and a head circle overlapping it, each filled
// with colour and outlined in black (3 px felt tip), two dark eyes on the head, one leg.
struct CreatureDrawing {
  cv::Mat bgr;
  DrawnEllipse body{{360, 330}, {220, 140}};
  DrawnEllipse head{{600, 200}, {95, 95}};
  DrawnEllipse leg{{300, 470}, {40, 70}};
  Point2 eye_left{565, 185}, eye_right{635, 185};
};
CreatureDrawing make_creature_drawing();

// Draws the ellipse filled with `fill` and outlined in black, 3 px, antialiased.
void draw_ellipse(cv::Mat& bgr, const DrawnEllipse& e, const cv::Scalar& fill);

// Points on the ellipse, `count` of them, counter-clockwise on screen from angle `phase`,
// displaced radially by `wobble_px` * sin(k theta) (a sloppy finger) and scaled by `scale`.
std::vector<Point2> ellipse_trace(const DrawnEllipse& e, int count, double wobble_px = 0,
                                  double scale = 1.0, double phase = 0, int waves = 5);

// Euclidean distance from p to the ellipse curve (dense sampling, accurate to ~0.01 px).
double distance_to_ellipse(const DrawnEllipse& e, const Point2& p);

}  // namespace cs::ui::test
