// Simple vector icons drawn with the painter, each in a square of side `size` centred on
// `centre`, in one colour; buttons put a short word next to them.
#pragma once

#include "touch_ui/gl/painter.h"

namespace cs::touch_ui {

enum class Icon {
  kCamera,
  kOutline,    // pencil tracing a loop
  kPlane,      // mirror: a dashed line between two halves
  kLandmarks,  // two dots joined
  kMidline,    // a curve with control points
  kUndo,
  kTwin,
  kPrint,
  kCheck,
  kArrowLeft,
  kArrowRight,
  kClose,
  kDepth,  // front/back arrows
  kPencil,
  kBack,  // backspace
  kStar,
  kPlus,
  kNone,  // draws nothing
};

void draw_icon(Painter& painter, Icon icon, Vec2 centre, float size, Color color);

}  // namespace cs::touch_ui
