// Every screen of the kiosk drawn as a view of its state (docs/session.md): attract, capture,
// annotate, build, preview, print, ticket, staff, the PIN pad and the idle countdown overlay.
// Places come from uilogic's layouts (touch_ui/layout.h: touch targets of at least 15 mm on
// the configured screen, the daemon's buttons where screen_button_at expects them). Screens
// draws a FrameModel (a snapshot of what the UI shows) with the painter, the glyph atlas and the
// mesh views; it holds the GL resources (drawing, viewfinder, QR, meshes) and must be used on the
// render thread with the display's context current.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipeline/io/annotations.h"
#include "printer_link/job_queue.h"
#include "session/session_state.h"
#include "touch_ui/annotate_controller.h"
#include "touch_ui/gl/icons.h"
#include "touch_ui/gl/mesh_view.h"
#include "touch_ui/gl/painter.h"
#include "touch_ui/gl/text.h"
#include "touch_ui/layout.h"

namespace cs::touch_ui {

// One filament the toy prints in (preview, filament printers): its swatch under the panel.
struct FilamentSwatch {
  std::string name;  // as staff named it in print.filaments ("red")
  Color colour;
};

// Everything one frame shows: the screen's layout (uilogic's cs::ui::ScreenLayout: every
// element's place, label, icon and action) and the state behind it. The layout is the same one
// the touch handling hit-tests, so what is drawn is what is touched.
struct FrameModel {
  kiosk::SessionState state = kiosk::SessionState::kAttract;
  ui::ScreenLayout layout;               // screen_layout(state) or the annotate controller's
  std::string message;                   // the daemon's line for the child
  double time_s = 0;                     // animation clock
  std::optional<int> idle_seconds_left;  // the countdown overlay when set
  // annotate
  Annotations annotations;  // the editor's (live) annotations, image pixels
  ui::AnnotateView annotate;
  bool can_undo = false;
  float turntable_yaw = 0;  // preview, radians
  // preview on a filament printer: the filaments used (the layout is ui::preview_layout with
  // as many colours); the panel image is set_filament_preview's.
  std::vector<FilamentSwatch> filament_swatches;
  std::string claim_code, ready_time;  // ticket
  std::vector<std::string> staff_jobs;
  // per staff job line, its toy's checks (SessionView::staff_job_toys): a tipping angle, a plinth
  // or small parts put a second line under the job's
  std::vector<printer::ToyChecks> staff_job_toys;
  std::optional<ui::ScreenLayout> pin_pad;        // the PIN pad over the screen
  std::optional<ui::ScreenLayout> print_confirm;  // "Print this one?" over the preview
  std::string pin_digits;
};

// The layout of the screen a state shows (not annotate, whose layout the controller owns).
ui::ScreenLayout layout_for(kiosk::SessionState state, const ui::ScreenConfig& config);
Rect to_rect(const ui::Rect& r);

class Screens {
 public:
  static render::Expected<std::unique_ptr<Screens>> create(
      const ui::ScreenConfig& config, const std::string& font_path = kDefaultFontPath);

  // Images (BGR or BGRA) shown by the screens; an empty image clears one.
  void set_drawing(const cv::Mat& image);
  void set_viewfinder(const cv::Mat& image);
  void set_ticket_images(const cv::Mat& qr, const cv::Mat& thumbnail);
  void set_live_mesh(const TriMesh& mesh) { live_->set_mesh(mesh); }
  render::Status set_preview_mesh(const TexturedMesh& mesh) {
    return preview_->set_textured_mesh(mesh);
  }
  bool has_preview_mesh() const { return !preview_->empty(); }
  // The filament panel of build/filament_preview.png (the toy in its filament colours, BGR);
  // an empty image clears it. `background` is the panel's own background, the card's colour.
  void set_filament_preview(const cv::Mat& panel, Color background);
  bool has_filament_preview() const { return filament_.texture.has_value(); }
  // Staff screen: the filament panel of each job line's build (empty where it has none).
  void set_staff_previews(const std::vector<cv::Mat>& panels);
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
  void element(const ui::Element& e, const FrameModel& m);
  void button(const Rect& r, const std::string& icon, const std::string& word, Color fill,
              Color ink);
  void text_in(const Rect& r, const std::string& text, float size_mm, Color ink);
  void draw_attract(const FrameModel& m);
  void draw_capture(const FrameModel& m);
  void draw_annotate(const FrameModel& m, bool flip_y);
  void draw_build(const FrameModel& m);
  void draw_preview(const FrameModel& m, bool flip_y);
  void draw_filament_panel(const FrameModel& m);
  void draw_print(const FrameModel& m);
  void draw_ticket(const FrameModel& m);
  void draw_staff(const FrameModel& m);
  void draw_toy_checks(const printer::ToyChecks& toy, Vec2 at);
  void draw_pin_pad(const FrameModel& m);
  void draw_print_confirm(const FrameModel& m);
  void draw_countdown(int seconds);
  void draw_message(const std::string& message, float y);
  void draw_creature(Vec2 centre, float size, float t);
  float mm(double millimetres) const { return metrics_.mm(millimetres); }

  ui::ScreenConfig config_;
  ScreenMetrics metrics_;
  std::unique_ptr<Painter> painter_;
  std::unique_ptr<GlyphAtlas> text_;
  std::unique_ptr<MeshView> live_, preview_;
  Image drawing_, viewfinder_, qr_, thumbnail_, filament_;
  Color filament_background_ = rgb(0xFFFFFF);
  std::vector<Image> staff_previews_;
  cv::Size drawing_size_;
};

}  // namespace cs::touch_ui
