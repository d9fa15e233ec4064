#include "firmware_host/annotate_input.h"

#include <opencv2/imgcodecs.hpp>

#include "pipeline/io/annotations.h"
#include "touch_ui/annotate_controller.h"

namespace cs::kiosk {

namespace {

class ControllerAnnotateInput final : public AnnotateInput {
 public:
  explicit ControllerAnnotateInput(const KioskConfig& config) {
    screen_.width_px = config.screen_width_px;
    screen_.height_px = config.screen_height_px;
    screen_.width_mm = config.screen_width_mm;
    screen_.height_mm = config.screen_height_mm;
  }

  // The controller (and its outline snapper, which analyses the drawing) is made at the
  // first finger on the screen: a script that only presses buttons costs nothing here.
  void begin(const SessionView& view) override {
    controller_.reset();
    view_ = view;
    changed_ = false;
  }

  UiAction touch(Phase phase, int finger, int x, int y, int64_t t_ms) override {
    if (!controller_) make_controller();
    if (!controller_) return UiAction::kNone;
    ui::TouchPoint p;
    p.phase = phase == Phase::kDown   ? ui::TouchPoint::Phase::kDown
              : phase == Phase::kMove ? ui::TouchPoint::Phase::kMove
                                      : ui::TouchPoint::Phase::kUp;
    p.finger = finger;
    p.x = x;
    p.y = y;
    p.t_ms = t_ms;
    // The element under a down, before the controller acts on it (it may relayout).
    const ui::Element* hit = phase == Phase::kDown ? controller_->layout().hit(x, y) : nullptr;
    const UiAction hit_action = hit ? hit->action : UiAction::kNone;
    const ui::ControllerResult r = controller_->handle(p);
    changed_ |= r.annotations_changed;
    if (r.action != UiAction::kNone) return r.action;
    // Nothing made on screen: the controller's own annotations are the empty start, and
    // "make it" means the daemon's fallback file.
    if (!changed_ && hit_action == UiAction::kMakeIt) return UiAction::kMakeIt;
    return UiAction::kNone;
  }

  std::optional<Annotations> annotations() override {
    if (!controller_ || !changed_) return std::nullopt;
    return controller_->editor().annotations();
  }

 private:
  void make_controller() {
    if (view_.drawing.empty()) return;
    const cv::Mat drawing = cv::imread(view_.drawing.string(), cv::IMREAD_COLOR);
    if (drawing.empty()) return;
    std::optional<Annotations> initial;
    if (!view_.annotations.empty()) {
      AnnotationLoadOptions options;
      options.drawing_size = Eigen::Vector2i(drawing.cols, drawing.rows);
      AnnotationLoadResult loaded = load_annotations(view_.annotations, options);
      if (loaded.ok()) initial = std::move(loaded.annotations);
    }
    controller_ = std::make_unique<ui::AnnotateController>(screen_, drawing, drawing.cols,
                                                           drawing.rows, initial);
  }

  ui::ScreenConfig screen_;
  SessionView view_;
  std::unique_ptr<ui::AnnotateController> controller_;
  bool changed_ = false;
};

}  // namespace

std::unique_ptr<AnnotateInput> make_controller_annotate_input(const KioskConfig& config) {
  return std::make_unique<ControllerAnnotateInput>(config);
}

}  // namespace cs::kiosk
