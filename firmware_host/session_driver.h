// Drives one session at a time through the state machine (docs/session.md has the graph): a
// handler per state, every move guarded by SessionMachine and autosaved, so that a restart
// resumes the session where it was. It owns the session's files; the printer, the camera and
// staff mode are services it is given.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "firmware_host/camera_service.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/printer_service.h"
#include "firmware_host/session_store.h"
#include "firmware_host/staff_console.h"
#include "session/session_state.h"
#include "session/session_ui.h"

namespace cs::kiosk {

// What a session takes besides the camera and the UI.
struct SessionInputs {
  // A rectified drawing (PNG) that becomes drawing.png on "shutter" instead of a camera
  // still run through capture: for the soak and fault tests that are not about capture.
  // Empty: the camera and the capture pipeline.
  std::string drawing;
  // Becomes annotations.json on "make it" when the UI makes none (take_annotations()).
  std::string annotations;
};

struct SessionOutcome {
  bool queued = false;   // a print job exists for the session
  bool started = false;  // the child touched the attract screen (a session folder exists)
  std::string session_id, claim_code;
  std::string message;  // the last thing the child was told (refusal, build failure), or ""
  int64_t job_id = 0;
  SessionState final_state = SessionState::kAttract;
};

class SessionDriver {
 public:
  SessionDriver(const KioskConfig& config, PrinterService& printer, CameraService& camera,
                StaffConsole& staff, std::function<void()> heartbeat);

  // After a restart: a session left on build goes back to annotate, one left on print is
  // queued (never twice), and one on capture, annotate or preview is kept for the next run().
  // What it found and did ("" if nothing).
  std::string restore();
  // One session, driven by `ui`: waits on attract for a touch, then follows the child's actions
  // until the kiosk is back on attract (done, cancel, idle timeout) or the UI ends. The first
  // session after restore() kept one resumes that one instead, on its screen.
  SessionOutcome run(SessionUi& ui, const SessionInputs& input);
  // A session waiting on the UI ends (as if the UI had gone) once `*flag` is true.
  void set_stop_flag(const std::atomic<bool>* flag) { stop_flag_ = flag; }

 private:
  struct Session;
  // attract: until a touch with a camera (true) or the UI ends (false).
  bool wait_on_attract(SessionUi& ui, bool use_camera, SessionOutcome& out);
  void enter(Session& s, SessionState to, const std::string& message);
  void go(Session& s, SessionState to, const std::string& message);
  // The handlers: build and print run without the child; the others answer an action.
  void on_build(Session& s);
  void on_print(Session& s);
  void on_capture(Session& s, UiAction a);
  void on_annotate(Session& s, UiAction a);
  void on_preview(Session& s, UiAction a);
  void on_ticket(Session& s, UiAction a);
  void on_staff_pin(Session& s);

  bool step(SessionMachine& machine, SessionRecord& record, SessionState to);
  // print -> ticket (job queued, ticket written) or print -> preview (refused).
  SessionOutcome queue_print(SessionMachine& machine, SessionRecord& record);
  // The slicer's estimates and the toy checks of a queued job's build, for its ticket and the
  // staff screen.
  void store_job_details(printer::JobQueue& queue, int64_t job_id, const std::string& build);
  std::string write_ticket(printer::JobQueue& queue, const SessionRecord& record,
                           const std::string& dir);
  bool build_model(SessionRecord& record, std::string* message);
  // One build of the worker at `height_mm` into the session's build/.
  bool run_worker(const SessionRecord& record, double height_mm, std::string* message);
  // annotate, "make it": the UI's annotations (validated against the drawing) or the fallback
  // file -> annotations.json. False with a child message.
  bool save_annotations(SessionUi& ui, const std::string& dir, const SessionInputs& input,
                        std::string* child_message);
  SessionView view_of(const SessionRecord* record, SessionState state) const;
  // The staff screen until staff exit (or the idle timeout): `machine` goes to staff and then
  // to attract; `record` (nullptr on attract) is autosaved on the way.
  void staff_screen(SessionUi& ui, SessionMachine& machine, SessionRecord* record);
  // Waits for the child's next action in short slices, keeping the watchdog heartbeat fresh.
  UiAction wait_for_action(SessionUi& ui, std::chrono::milliseconds timeout);

  const KioskConfig& config_;
  PrinterService& printer_;
  CameraService& camera_;
  StaffConsole& staff_;
  std::function<void()> heartbeat_;
  std::optional<SessionRecord> resume_;  // run() starts with it instead of attract
  const std::atomic<bool>* stop_flag_ = nullptr;
};

}  // namespace cs::kiosk
