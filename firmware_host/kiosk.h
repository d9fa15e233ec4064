// The kiosk: drives sessions through the state machine (docs/session.md), runs the pipeline
// worker, owns the job queue and the printer thread (spooler over the printer link).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "firmware_host/camera/camera_source.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/session_store.h"
#include "firmware_host/session_ui.h"
#include "pipeline/capture/camera_calibration.h"
#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"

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

// The child-facing line while the kiosk has no camera: the session stays on attract.
inline constexpr const char* kCameraRestingMessage = "The camera is resting: please ask staff";

struct SessionOutcome {
  bool queued = false;   // a print job exists for the session
  bool started = false;  // the child touched the attract screen (a session folder exists)
  std::string session_id, claim_code;
  std::string message;  // the last thing the child was told (refusal, build failure), or ""
  int64_t job_id = 0;
  SessionState final_state = SessionState::kAttract;
};

class Kiosk {
 public:
  explicit Kiosk(KioskConfig config);
  ~Kiosk();
  Kiosk(const Kiosk&) = delete;
  Kiosk& operator=(const Kiosk&) = delete;

  // Opens the queue (recovering it after a crash), restores an unfinished session and
  // starts the printer thread.
  bool start(std::string* error);
  void stop();

  // One session, driven by `ui`: waits on the attract screen for a touch, then follows the
  // child's actions through the state machine until the kiosk is back on attract (done,
  // cancel, idle timeout) or the UI ends (UiAction::kEnd). The first session after a
  // restart that found a session on capture, annotate or preview resumes that one instead,
  // on its screen.
  SessionOutcome run_session(SessionUi& ui, const SessionInputs& input);
  // Waits until no job is queued, sending, sent or printing (or the timeout).
  bool wait_until_idle(std::chrono::milliseconds timeout);
  std::optional<printer::Job> job(int64_t id) const;
  std::vector<printer::Job> jobs() const;
  std::string status_line() const;
  int purge_expired();

  // Opens the configured camera (camera.backend, camera.device) and loads the calibration
  // (camera.calibration). A missing camera is not an error of the kiosk: camera_status()
  // says why, sessions stay on attract with kCameraRestingMessage, and every touch on
  // attract tries to open it again. Returns whether the camera is open.
  bool open_camera();
  std::string camera_status() const;

  // A session waiting on the UI ends (as if the UI had gone) once `*flag` is true: the
  // daemon's SIGTERM handler sets it.
  void set_stop_flag(const std::atomic<bool>* flag) { stop_flag_ = flag; }

  void heartbeat() { heartbeat_ = std::chrono::steady_clock::now().time_since_epoch().count(); }
  std::chrono::steady_clock::time_point last_heartbeat() const {
    return std::chrono::steady_clock::time_point(
        std::chrono::steady_clock::duration(heartbeat_.load()));
  }
  // What start() found and did about an unfinished session ("" if none).
  const std::string& restore_note() const { return restore_note_; }

 private:
  bool step(SessionMachine& machine, SessionRecord& record, SessionState to);
  // print -> ticket (job queued, ticket written) or print -> preview (refused).
  SessionOutcome queue_print(SessionMachine& machine, SessionRecord& record);
  bool build_model(SessionRecord& record, std::string* message);
  // One build of the worker at `height_mm` into the session's build/.
  bool run_worker(const SessionRecord& record, double height_mm, std::string* message);
  // capture: the still -> photo.png -> capture pipeline -> drawing.png. False with the
  // child's instruction (refusal_message) when the photo cannot be used.
  bool take_still(const std::string& dir, std::string* child_message);
  void start_viewfinder(SessionUi& ui);
  void stop_viewfinder();
  // annotate, "make it": the UI's annotations (validated against the drawing) or the
  // fallback file -> annotations.json. False with a child message.
  bool save_annotations(SessionUi& ui, const std::string& dir, const SessionInputs& input,
                        std::string* child_message);
  SessionView view_of(const SessionRecord* record, SessionState state) const;
  // Checks a typed staff PIN (constant-time), with 5 tries then a lockout.
  bool check_staff_pin(const std::string& pin, std::string* message);
  // The staff screen until staff exit (or the idle timeout): `machine` goes to staff and
  // then to attract; `record` (nullptr on attract) is autosaved on the way.
  void staff_screen(SessionUi& ui, SessionMachine& machine, SessionRecord* record);
  std::string run_staff_command(const StaffCommand& command);
  // The printer's printer-volume-supported, else printer.build_volume_mm; 0s = unknown.
  std::array<double, 3> build_volume() const;
  // Waits for the child's next action in short slices, keeping the watchdog heartbeat fresh.
  UiAction wait_for_action(SessionUi& ui, std::chrono::milliseconds timeout);
  void restore_session();
  void printer_loop();
  // Staff cancels from another process land in the queue; while the printer thread is busy
  // sending that job, this thread aborts the send (pending USB transfers are cancelled).
  void cancel_watch_loop();

  KioskConfig config_;
  std::unique_ptr<printer::JobQueue> queue_;  // the session thread's connection
  mutable std::mutex queue_mutex_;
  std::thread printer_thread_, cancel_thread_;
  std::mutex driver_mutex_;
  std::shared_ptr<printer::PrinterDriver> driver_;  // the printer thread's, while it runs
  std::atomic<bool> stopping_{false};
  std::atomic<bool> printer_ready_{false};
  mutable std::mutex status_mutex_;
  std::string printer_status_ = "printer: starting";
  std::atomic<std::chrono::steady_clock::rep> heartbeat_{0};
  std::string restore_note_;
  std::optional<SessionRecord> resume_;  // run_session starts with it instead of attract
  mutable std::mutex camera_mutex_;
  std::unique_ptr<camera::CameraSource> camera_;
  std::string camera_status_ = "camera: not opened";
  std::optional<capture::CameraCalibration> calibration_;
  int pin_failures_ = 0;
  std::chrono::steady_clock::time_point pin_locked_until_{};
  std::array<double, 3> printer_volume_mm_{0, 0, 0};  // under status_mutex_
  std::string staff_note_;                            // under status_mutex_: last refusal
  const std::atomic<bool>* stop_flag_ = nullptr;
};

}  // namespace cs::kiosk
