// The annotate screen's touch controller (issue #5): touch events in screen px -> editor
// operations, through the annotate layout. Headless; the painter (touch_ui/gl) draws what
// view() says and the live 3D view from live_annotations().
//
// Gestures (docs/touch_ui.md, "Annotate screen: tools and gestures"): buttons act on press
// (never on release, no double taps); one finger at a time (others are ignored until it
// lifts); in the drawing the current tool decides what a finger does:
//   outline   trace around the part, lift to finish (snapped to the drawing's contours);
//   plane     drag a line: its direction is the plane's projected normal, its length the tilt;
//   landmarks two taps: first point, then its partner (each placed where the finger lifts);
//   midline   drag across the part to make it; then drag its dots, tap on it to add a dot.
// The staff corner is the UI's (hold for 3 s); the controller ignores touches there.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "touch_ui/annotation_editor.h"
#include "touch_ui/layout.h"
#include "touch_ui/outline_snapping.h"

namespace cs::ui {

// One touch event (libinput or a touch script), screen px, origin top left. An up's position
// is not used (libinput's touch up and a script's `up ID` have none): the finger lifts where
// its last down or move put it.
struct TouchPoint {
  enum class Phase { kDown, kMove, kUp };
  Phase phase = Phase::kDown;
  int finger = 0;
  double x = 0, y = 0;
  int64_t t_ms = 0;
};

enum class Tool { kOutline, kPlane, kLandmarks, kMidline };
const char* to_string(Tool tool);

struct AnnotateControllerOptions {
  EditorOptions editor;
  SnapOptions snapping;
  bool snap_outline = true;       // with a drawing
  double tap_slop_mm = 4.0;       // a touch that moves less than this is a tap
  double handle_radius_mm = 7.5;  // a finger this close to a midline dot grabs it
  double snap_band_mm = 7.5;      // half a finger: the outline snapping band on screen
};

// What the renderer draws on top of the drawing and layout (screen px).
struct AnnotateView {
  Tool tool = Tool::kOutline;
  int selected_part = -1;
  // Every part's outline and landmark pairs as they are now (with the gesture in progress).
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  std::vector<std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>> landmarks;
  std::vector<Eigen::Vector2d> stroke;  // outline or midline stroke in progress
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> drag_line;  // plane drag line
  std::optional<Ellipse> rotated_circle;  // plane tool: the live (or current) rotated circle
  std::optional<Eigen::Vector2d> pending_landmark;  // waiting for its partner
  std::optional<Eigen::Vector2d> landmark_finger;   // where the next landmark would go
  std::vector<Eigen::Vector2d> midline_handles;
  int active_handle = -1;
  double slider_value = 0.5;
  bool valid = false;   // the annotations are a valid file ("make it" builds)
  std::string message;  // the last refusal or hint for the child ("" for none)
};

// What one event did.
struct ControllerResult {
  UiAction action = UiAction::kNone;  // retake, make_it or cancel for the daemon
  bool annotations_changed = false;   // a committed change (autosaved, undo step)
  bool live_changed = false;          // live_annotations() differ: re-request the live model
};

class AnnotateController {
 public:
  // `drawing_bgr8` may be empty (no snapping). The editor starts from `initial` (resume or
  // suggestions) or with one empty part "body".
  AnnotateController(const ScreenConfig& screen, const cv::Mat& drawing_bgr8, int image_width,
                     int image_height, const std::optional<Annotations>& initial = std::nullopt,
                     const AnnotateControllerOptions& options = {});

  ControllerResult handle(const TouchPoint& touch);
  // make_it is reported only when the annotations are valid; otherwise it says why.

  const AnnotationEditor& editor() const { return editor_; }
  // Edits made here directly (resume, tests) are picked up by the next call of any method.
  AnnotationEditor& editor() { return editor_; }
  const ScreenLayout& layout() const {
    sync();
    return layout_;
  }
  const DrawingViewport& viewport() const { return *layout().drawing; }
  AnnotateView view() const;
  Tool tool() const { return tool_; }
  void set_tool(Tool tool);

  // The annotations with the gesture in progress applied (plane drag, midline dot, slider),
  // for the live 3D view; equal to editor().annotations() when no finger is down.
  const Annotations& live_annotations() const {
    sync();
    return live_;
  }
  uint64_t live_revision() const {
    sync();
    return live_revision_;
  }

 private:
  enum class Gesture { kNone, kButton, kSlider, kStroke, kPlaneDrag, kLandmark, kHandle, kIgnored };
  // Layout and live annotations follow the editor's revision (relayout and reset_live).
  void sync() const;
  void relayout() const;
  void reset_live() const;
  void set_message(const EditResult& r);
  ControllerResult press(const Element& element);
  ControllerResult down_in_drawing(const Eigen::Vector2d& image);
  ControllerResult move(const TouchPoint& touch);
  ControllerResult up(const TouchPoint& touch);
  double mm_to_image_px(double mm) const;
  double tap_slop_px() const;

  ScreenConfig screen_;
  AnnotateControllerOptions options_;
  AnnotationEditor editor_;
  std::unique_ptr<OutlineSnapper> snapper_;
  mutable ScreenLayout layout_;
  mutable uint64_t synced_revision_ = ~uint64_t{0};
  Tool tool_ = Tool::kOutline;
  Gesture gesture_ = Gesture::kNone;
  int finger_ = -1;
  Eigen::Vector2d down_screen_ = Eigen::Vector2d::Zero(), last_screen_ = Eigen::Vector2d::Zero();
  double travel_px_ = 0;  // farthest the finger got from where it touched
  std::vector<Point2> stroke_image_;
  std::optional<Point2> pending_landmark_;
  int handle_ = -1;
  double slider_live_ = 0.5;
  std::string message_;
  mutable Annotations live_;
  mutable uint64_t live_revision_ = 0;
};

}  // namespace cs::ui
