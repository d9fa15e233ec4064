// Screen layouts of the touch UI (issue #5), in screen pixels, from the configured screen size
// in pixels and millimetres (docs/session.md: screen.width_px, height_px, width_mm, height_mm).
//
// In: the screen configuration (and, for the annotate screen, the drawing's size and the part
// list). Out: every element of a screen with an id, a rect (screen px, origin top left), a
// short word label and an icon name for the painter (touch_ui/gl), and the action it reports.
// The daemon's button regions (session/session_ui.h, screen_button_at) are where this
// layout puts those buttons, so a tap means the same to the daemon and to the screen. Every
// touch target is at least `min_target_mm` in both dimensions (violations() lists any that
// a too-small screen forces below it).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "session/session_state.h"
#include "session/session_ui.h"

namespace cs::ui {

using kiosk::SessionState;
using kiosk::UiAction;

struct ScreenConfig {
  int width_px = 1920, height_px = 1080;
  double width_mm = 344, height_mm = 194;
  double min_target_mm = 15.0;  // children's fingers
  double px_per_mm_x() const { return width_px / width_mm; }
  double px_per_mm_y() const { return height_px / height_mm; }
  double px_per_mm() const { return 0.5 * (px_per_mm_x() + px_per_mm_y()); }
};

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;  // screen px; contains [x, x + w) x [y, y + h)
  bool contains(double px, double py) const {
    return px >= x && px < x + w && py >= y && py < y + h;
  }
  Eigen::Vector2d centre() const { return {x + 0.5 * w, y + 0.5 * h}; }
  bool empty() const { return w <= 0 || h <= 0; }
};

enum class ElementKind {
  kButton,    // acts on press
  kHoldArea,  // invisible target held for a while (the staff corner)
  kSlider,    // horizontal, value 0..1 from left to right
  kViewport,  // the drawing (annotate) or the viewfinder (capture)
  kView3d,    // live 3D view (annotate) or turntable (preview): swipes rotate it
  kText,      // message, guidance, progress, claim code
  kImage,     // QR code, thumbnail
};

struct Element {
  std::string id;  // "undo", "tool_outline", "part_2", "retake", "pin_7", ...
  ElementKind kind = ElementKind::kButton;
  Rect rect;
  std::string label;                  // one or two short words ("" for viewports and hold areas)
  std::string icon;                   // icon name for the painter ("" for none)
  UiAction action = UiAction::kNone;  // what the daemon is told (kNone: handled by the UI)
  bool touch_target() const { return kind == ElementKind::kButton || kind == ElementKind::kSlider; }
};

// The drawing fitted (uniform scale, centred) into the annotate screen's drawing viewport.
struct DrawingViewport {
  Rect rect;        // the viewport on screen
  Rect image_rect;  // where the whole image lands inside it
  int image_width = 0, image_height = 0;
  double scale = 1.0;                 // screen px per image px
  double offset_x = 0, offset_y = 0;  // screen position of image point (0, 0)
  Eigen::Vector2d to_image(const Eigen::Vector2d& screen) const;
  Eigen::Vector2d to_screen(const Eigen::Vector2d& image) const;
  bool contains_image_point(const Eigen::Vector2d& image) const;  // inside [0, W] x [0, H]
};

struct ScreenLayout {
  SessionState state = SessionState::kAttract;
  bool pin_pad = false;  // the staff PIN pad (drawn over any screen but build)
  std::vector<Element> elements;
  std::optional<DrawingViewport> drawing;  // annotate only
  // The element with this id, or nullptr.
  const Element* find(const std::string& id) const;
  // The topmost touch target (button, slider, hold area) under the point, or nullptr.
  const Element* hit(double x, double y) const;
};

// What the annotate screen's part list shows.
struct PartListView {
  std::vector<std::string> names;  // all parts, creation order
  int selected = 0;
};

// Layout of a screen. For kAnnotate use annotate_layout (this one gives it without a drawing
// and with an empty part list).
ScreenLayout screen_layout(SessionState state, const ScreenConfig& config);

// The annotate screen: top bar (close, tool bar, undo, staff corner), part list column
// (parts, add part, make a twin), drawing viewport, live 3D view with thickness slider and
// depth -/+, bottom bar (retake, make it). At most `max_visible_parts()` part buttons: a window
// of the list that holds the selected part.
ScreenLayout annotate_layout(const ScreenConfig& config, int image_width, int image_height,
                             const PartListView& parts);
int max_visible_parts(const ScreenConfig& config);

// The preview screen. With `filament_colours` > 0 (a filament printer whose paint stage
// rendered build/filament_preview.png) the turntable takes the left half of the middle band
// and the right half shows what will print: "filament_caption" (text, "This is how it will
// print: 3 colours"), "filament_panel" (image, square) and one "filament_swatch_K" (image)
// per colour in a row under it. With 0 it is screen_layout(kPreview).
ScreenLayout preview_layout(const ScreenConfig& config, int filament_colours);

// The staff PIN pad: digits 0-9 ("pin_0".."pin_9"), "pin_clear", "pin_ok", "pin_close".
ScreenLayout pin_pad_layout(const ScreenConfig& config);

// The print confirm dialog over the preview ("Print this one?"): "print_question" (text),
// "print_yes" (reports kPrint) and "print_no" (closes the dialog; handled by the UI).
ScreenLayout print_confirm_layout(const ScreenConfig& config);

// Touch targets smaller than config.min_target_mm in either dimension, as "id: W x H mm".
std::vector<std::string> violations(const ScreenLayout& layout, const ScreenConfig& config);

}  // namespace cs::ui
