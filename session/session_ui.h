// What the kiosk daemon drives on the screen and reads back from it (docs/session.md): the
// session contract. The touch UI (touch_ui/) implements SessionUi, and so does a replayed touch
// script (touch_script.h) for --simulate and the tests. The daemon owns the state machine and
// every file of a session: a UI only shows states and the view it is given, and reports the
// child's actions on the current screen.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipeline/io/annotations.h"

#include "printer_link/job_queue.h"
#include "session/session_state.h"

namespace cs::kiosk {

// The buttons of the screens (their places: screen_button_at). kTouch is a touch anywhere
// on the attract screen.
enum class UiAction {
  kNone,  // nothing happened within the timeout (idle)
  kEnd,   // the input is gone (script finished or failed, UI closed): end the session
  kTouch,
  kShutter,  // capture: take the still
  kRetake,   // annotate: back to capture
  kMakeIt,   // annotate: annotations are done, build
  kChange,   // preview: back to annotate
  kPrint,    // preview
  kDone,     // ticket
  kCancel,   // capture, annotate: back to attract
  // Staff: the staff gesture (hold the top-right corner for 3 s, any screen but build) opens
  // the UI's own PIN pad; its OK button reports kStaffPin, and take_pin() has the digits.
  kStaffPin,
  kStaffCommand,  // staff screen: take_staff_command() says which (exit, cancel, ...)
};
const char* to_string(UiAction action);
UiAction parse_ui_action(const std::string& name);  // "make_it" -> kMakeIt; kNone if unknown

// The printed figure's label (a toy with small parts, EN 71-1 / 16 CFR 1501: not for children
// under 36 months): on every claim ticket, in ticket.json's "age_warning" and on its screen.
inline constexpr char kAgeWarning[] = "Not for children under 3";

// A filament printer's preview of a build (build/filament_preview.png and the .json beside it,
// read by the daemon): the toy in full colour next to the same view in the loaded filaments.
struct FilamentPreview {
  struct Filament {
    std::string name;
    std::array<std::uint8_t, 3> srgb{};
  };
  std::filesystem::path image;      // absolute path of filament_preview.png
  int panel_px = 0, panel_top = 0;  // image rows panel_top.. hold the two panels side by side
  std::array<std::uint8_t, 3> background{};  // sRGB of the panels' background
  std::vector<Filament> used;                // the filaments the toy prints in, T0 first
};

// What a screen shows besides its state and message. The daemon calls set_view() before
// show() whenever it changes; paths are absolute, "" where the state has none.
struct SessionView {
  std::string session_id;
  std::filesystem::path session_dir;    // the session folder (docs/session.md); "" on attract
  std::filesystem::path drawing;        // annotate, preview: the rectified drawing.png
  std::filesystem::path annotations;    // annotate: annotations.json to resume from, if any
  std::filesystem::path model;          // preview: build/creature.glb
  std::filesystem::path preview_image;  // preview: build/preview.png
  // preview, filament printer (printer.driver = marlin) only: the toy in the loaded filaments.
  std::optional<FilamentPreview> filament_preview;
  std::string claim_code, ready_time;   // ticket ("K7Q-4M2", "15:40")
  std::filesystem::path ticket_qr;      // ticket: ticket_qr.png
  std::vector<std::string> staff_jobs;  // staff: one line per job, newest first
  // staff, filament printer: per job line, its build's filament preview (nullopt for none)
  std::vector<std::optional<FilamentPreview>> staff_job_previews;
  // staff: per job line, what its build found about the toy (tipping angle, small parts;
  // unknown for a build without them)
  std::vector<printer::ToyChecks> staff_job_toys;
};

struct StaffCommand {
  enum class Verb { kExit, kCancel, kReprint, kApprove };
  Verb verb = Verb::kExit;
  int64_t job_id = 0;  // cancel, reprint, approve
};

class SessionUi {
 public:
  virtual ~SessionUi() = default;
  // The daemon entered `state`; `message` is one line for the child (may be empty).
  virtual void show(SessionState state, const std::string& message) = 0;
  // Waits at most `timeout` for the child's next action on the screen last shown.
  virtual UiAction next_action(std::chrono::milliseconds timeout) = 0;

  virtual void set_view(const SessionView& view) { (void)view; }
  // capture: a low-resolution viewfinder frame (BGR), from the camera's thread.
  virtual void show_viewfinder(const cv::Mat& frame_bgr) { (void)frame_bgr; }
  // After kMakeIt: the annotations made on the annotate screen (image pixels of the session's
  // drawing). nullopt when this UI makes none: the daemon then uses SessionInputs.
  virtual std::optional<Annotations> take_annotations() { return std::nullopt; }
  // After kStaffPin: the digits typed on the PIN pad.
  virtual std::string take_pin() { return {}; }
  // After kStaffCommand.
  virtual StaffCommand take_staff_command() { return {}; }
};

// The button under screen point (x, y) on `state`'s screen of a `width` x `height` display;
// kNone where there is none. The layout is the one docs/session.md documents.
UiAction screen_button_at(SessionState state, int x, int y, int width, int height);

}  // namespace cs::kiosk
