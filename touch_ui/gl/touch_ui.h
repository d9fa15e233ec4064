// TouchUi: the kiosk's touch screen, implementing cs::kiosk::SessionUi (docs/session.md).
//
// A render thread owns the display (and so the GL context) and draws the screen of the state
// last shown at the display's rate; it also polls the touch input and turns touches into the
// screen's logic: button presses (acting on touch down), the preview's swipe, the staff gesture
// (3 s hold in the top-right corner opens the PIN pad on any screen but build), the PIN pad and
// the staff buttons, and on annotate uilogic's cs::ui::AnnotateController (with its editor's
// autosave into the session folder) and cs::ui::LiveModel, which models the selected part on its
// own worker thread for the live 3D view. next_action() hands the actions to the daemon's thread.
// File loading (set_view) happens on the caller's thread; the render thread only uploads. Nothing
// here throws across the interface.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipeline/core/textured_mesh.h"
#include "session/session_ui.h"
#include "touch_ui/annotate_controller.h"
#include "touch_ui/gl/display.h"
#include "touch_ui/gl/screens.h"
#include "touch_ui/gl/touch_input.h"
#include "touch_ui/live_model.h"

namespace cs::touch_ui {

struct TouchUiOptions {
  std::string display = "offscreen";
  DisplayOptions display_options;
  std::string input = "script";
  TouchInputOptions input_options;
  // The configured screen (docs/session.md screen.*); its pixel size is replaced by the
  // display's.
  ui::ScreenConfig screen;
  std::string font_path = kDefaultFontPath;
  int idle_timeout_s = 90;    // timeouts.idle_s
  int ticket_timeout_s = 60;  // timeouts.ticket_s
  int countdown_s = 10;       // the countdown overlay shows for the last this many seconds
  double staff_hold_s = 3.0;
  double max_fps = 0;      // 0: the display's refresh rate
  bool live_model = true;  // model the selected part for the live 3D view
};

class TouchUi final : public kiosk::SessionUi {
 public:
  // Starts the render thread and waits until the display and input are up; an error otherwise
  // (the display's, the input's or the screens', with its code).
  static render::Expected<std::unique_ptr<TouchUi>> create(TouchUiOptions options);
  ~TouchUi() override;

  void show(kiosk::SessionState state, const std::string& message) override;
  kiosk::UiAction next_action(std::chrono::milliseconds timeout) override;
  void set_view(const kiosk::SessionView& view) override;
  void show_viewfinder(const cv::Mat& frame_bgr) override;
  std::optional<Annotations> take_annotations() override;
  std::string take_pin() override;
  kiosk::StaffCommand take_staff_command() override;

  // Restarts a scripted input (each session replays the script).
  void rewind_input();
  // Why the input ended, "" if it did not.
  std::string input_error() const;
  // For tests and benchmarks: waits until `n` more frames are drawn (false on timeout), the
  // last frame (offscreen display only; empty otherwise), frames drawn so far, and for each
  // frame that showed new touches the latency: milliseconds from the oldest of those touches
  // (InputEvent::at) to the end of that frame.
  bool wait_frames(int n, std::chrono::milliseconds timeout);
  cv::Mat last_frame();
  int64_t frames() const { return frames_.load(); }
  std::vector<double> input_latencies_ms();
  // Replaces the preview's mesh directly (tests; set_view loads build/creature_print.obj).
  void set_preview_mesh(TexturedMesh mesh);

 private:
  explicit TouchUi(TouchUiOptions options);
  // The render thread: set_up, then per frame poll_input, take_pending_state, handle,
  // follow_staff_gesture, update_live_model, draw_frame and record_frame.
  using Clock = std::chrono::steady_clock;
  void render_loop(std::promise<render::Status>* started);
  render::Status set_up();  // display, input, screens and live model
  // Rewinds the input if asked, then waits for touches until `next_frame` (sets *ended when the
  // input ends).
  void poll_input(Clock::time_point next_frame, bool* ended, std::vector<InputEvent>* events);
  void take_pending_state(double now_s);  // what the daemon's thread handed over
  void follow_staff_gesture(double now_s);
  void update_live_model();
  bool draw_frame(double now_s, double fps);  // false when the display failed
  // Input latency of the frame shown at `shown_at`, the frame read back, the frame count.
  void record_frame(Clock::time_point shown_at, std::vector<Clock::time_point>* unshown);
  void handle(const InputEvent& e, double now_s);
  void start_annotate();
  void push_action(kiosk::UiAction a);
  FrameModel frame_model(double now_s);
  ui::ScreenLayout layout_shown() const;  // the layout of shown_ (render thread)

  TouchUiOptions options_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> frames_{0};

  mutable std::mutex mutex_;
  std::condition_variable actions_cv_, frames_cv_;
  std::deque<kiosk::UiAction> actions_;
  bool input_ended_ = false;
  bool rewind_requested_ = false;
  std::string input_error_;
  kiosk::SessionState state_ = kiosk::SessionState::kAttract;
  std::string message_;
  bool state_changed_ = true;
  kiosk::SessionView view_;
  // Loaded by set_view on the caller's thread, uploaded by the render thread.
  bool drawing_pending_ = false, preview_pending_ = false, ticket_pending_ = false;
  cv::Mat drawing_, qr_, thumbnail_;
  std::optional<Annotations> resume_;
  std::optional<TexturedMesh> preview_mesh_;
  // build/filament_preview.png's filament panel and swatches (filament printers only).
  bool filament_pending_ = false;
  cv::Mat filament_panel_;
  Color filament_background_;
  std::vector<FilamentSwatch> filament_swatches_pending_;
  std::vector<cv::Mat> staff_previews_;  // per staff job line, its filament panel or empty
  cv::Mat viewfinder_;
  bool viewfinder_pending_ = false;
  std::string pin_taken_;
  std::deque<kiosk::StaffCommand> staff_taken_;  // one per kStaffCommand not yet taken
  std::optional<Annotations> annotations_taken_;
  bool want_frame_ = false;
  cv::Mat frame_;
  std::vector<double> latencies_;

  // Render-thread state.
  std::unique_ptr<Display> display_;
  std::unique_ptr<TouchInput> input_;
  std::unique_ptr<Screens> screens_;
  ui::ScreenConfig config_;
  std::unique_ptr<ui::AnnotateController> controller_;
  std::unique_ptr<ui::LiveModel> live_model_;
  uint64_t live_requested_ = 0;
  int64_t live_shown_generation_ = 0;
  kiosk::SessionState shown_ = kiosk::SessionState::kAttract;
  double last_activity_s_ = 0;
  float yaw_ = 0, yaw_velocity_ = 0;
  bool pin_pad_ = false;
  std::string pin_digits_;
  bool print_confirm_ = false;                     // "Print this one?" over the preview
  std::vector<FilamentSwatch> filament_swatches_;  // shown with the filament panel
  struct Finger {
    bool down = false;
    float x0 = 0, y0 = 0, x = 0, y = 0;
    double since_s = 0;
  };
  Finger fingers_[10];
};

// The factory the daemon selects the UI with: display and input backends by name.
render::Expected<std::unique_ptr<kiosk::SessionUi>> make_touch_ui(TouchUiOptions options);

}  // namespace cs::touch_ui
