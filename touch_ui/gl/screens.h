// Every screen of the kiosk drawn as a view of its state (docs/session.md): attract, capture,
// annotate, build, preview, print, ticket, staff, the PIN pad and the idle countdown overlay.
// ScreenLayout places every touch target (at least 15 mm on the configured screen); the
// buttons the daemon knows sit where cs::kiosk::screen_button_at expects them. Screens draws a
// FrameModel (a snapshot of what the UI shows) with the painter, the glyph atlas and the mesh
// views; it holds the GL resources (drawing, viewfinder, QR, meshes) and must be used on the
// render thread with the display's context current.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "firmware_host/session_state.h"
#include "pipeline/io/annotations.h"
#include "touch_ui/gl/icons.h"
#include "touch_ui/gl/mesh_view.h"
#include "touch_ui/gl/painter.h"
#include "touch_ui/gl/text.h"

namespace cs::touch_ui {

// The annotate screen's four tools (paper section 4.1), in tool-bar order.
enum class AnnotateTool { kOutline, kPlane, kLandmarks, kMidline };
inline constexpr int kToolCount = 4;

// Where everything is on a width x height screen.
struct ScreenLayout {
  ScreenLayout(int width, int height, const ScreenMetrics& metrics);
  int width, height;
  float px_per_mm;
  Rect top_bar, bottom_bar;
  Rect close, staff_corner;                          // docs/session.md regions
  Rect bar_left, bar_centre, bar_right;              // bottom bar buttons (retake / make it ...)
  // capture
  Rect viewfinder;
  // annotate
  Rect tools[kToolCount];
  Rect drawing_area, live_view, part_list, twin, depth_up, depth_down, undo, slider, add_part;
  // preview
  Rect turntable;
  // PIN pad: 1..9, back, 0, OK; and its close
  Rect pin_keys[12], pin_close, pin_display;
  // staff
  Rect staff_exit;
  Rect staff_row(int i) const;                 // job line i
  Rect staff_button(int row, int which) const;  // 0 cancel, 1 reprint, 2 approve
  int staff_rows() const { return 6; }
  // The drawing of w x h pixels fitted into drawing_area: image (u, v) -> screen.
  Rect drawing_rect(int image_w, int image_h) const;
};

// What the annotate screen shows besides the annotations.
struct AnnotateView {
  Annotations annotations;  // parts so far, image pixels
  int selected_part = 0;
  AnnotateTool tool = AnnotateTool::kOutline;
  std::vector<Point2> stroke;             // the finger's trace in progress (image pixels)
  std::optional<Point2> pending_landmark; // first tap of a pair
  std::optional<Point2> plane_drag_from, plane_drag_to;  // a symmetry drag in progress
  int dragged_midline_point = -1;
  bool can_undo = false;
  std::string hint;  // one short line ("Trace around the head with your finger")
};

struct FrameModel {
  kiosk::SessionState state = kiosk::SessionState::kAttract;
  std::string message;  // the daemon's line for the child
  double time_s = 0;    // animation clock
  std::optional<int> idle_seconds_left;  // the countdown overlay when set
  // capture: guidance line (e.g. "Hold your drawing inside the frame")
  std::string guidance = "Hold your drawing inside the frame";
  AnnotateView annotate;
  float turntable_yaw = 0;  // preview, radians
  std::string claim_code, ready_time;  // ticket
  std::vector<std::string> staff_jobs;
  bool pin_pad = false;
  std::string pin_digits;
};

class Screens {
 public:
  static render::Expected<std::unique_ptr<Screens>> create(
      const ScreenMetrics& metrics, const std::string& font_path = kDefaultFontPath);

  // Images (BGR or BGRA) shown by the screens; an empty image clears one.
  void set_drawing(const cv::Mat& image);
  void set_viewfinder(const cv::Mat& image);
  void set_ticket_images(const cv::Mat& qr, const cv::Mat& thumbnail);
  void set_live_mesh(const TriMesh& mesh) { live_->set_mesh(mesh); }
  render::Status set_preview_mesh(const TexturedMesh& mesh) {
    return preview_->set_textured_mesh(mesh);
  }
  bool has_preview_mesh() const { return !preview_->empty(); }
  int drawing_width() const { return drawing_size_.width; }
  int drawing_height() const { return drawing_size_.height; }

  // Draws the frame into the bound framebuffer of width x height pixels.
  void draw(const FrameModel& model, int width, int height, bool flip_y = false);
  Painter& painter() { return *painter_; }
  GlyphAtlas& text() { return *text_; }

 private:
  Screens() = default;
  struct Image {
    std::optional<render::GlTexture> texture;
    cv::Size size;
  };
  void upload(Image& slot, const cv::Mat& image);
  void button(const Rect& r, Icon icon, const std::string& word, Color fill, Color ink,
              bool big = false);
  void title(const ScreenLayout& l, const std::string& text);
  void draw_attract(const ScreenLayout& l, const FrameModel& m);
  void draw_capture(const ScreenLayout& l, const FrameModel& m);
  void draw_annotate(const ScreenLayout& l, const FrameModel& m, bool flip_y);
  void draw_build(const ScreenLayout& l, const FrameModel& m);
  void draw_preview(const ScreenLayout& l, const FrameModel& m, bool flip_y);
  void draw_print(const ScreenLayout& l, const FrameModel& m);
  void draw_ticket(const ScreenLayout& l, const FrameModel& m);
  void draw_staff(const ScreenLayout& l, const FrameModel& m);
  void draw_pin_pad(const ScreenLayout& l, const FrameModel& m);
  void draw_countdown(const ScreenLayout& l, int seconds);
  void draw_message(const ScreenLayout& l, const std::string& message);
  void draw_creature(Vec2 centre, float size, float t);

  ScreenMetrics metrics_;
  std::unique_ptr<Painter> painter_;
  std::unique_ptr<GlyphAtlas> text_;
  std::unique_ptr<MeshView> live_, preview_;
  Image drawing_, viewfinder_, qr_, thumbnail_;
  cv::Size drawing_size_;
};

}  // namespace cs::touch_ui
