// The kiosk: drives sessions through the state machine (docs/session.md), runs the pipeline
// worker, owns the job queue and the printer thread (spooler over the printer link).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "firmware_host/kiosk_config.h"
#include "firmware_host/session_store.h"
#include "firmware_host/session_ui.h"
#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"

namespace cs::kiosk {

// What the camera and the annotate screen hand over. Until firmware_host/camera and the
// touch UI are wired in, the still is a rectified drawing file (the file camera) and the
// annotate screen's result is a finished annotation file.
struct SessionInputs {
  std::string drawing;      // PNG, becomes the session's drawing.png on "shutter"
  std::string annotations;  // becomes annotations.json on "make it"
};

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
  const std::atomic<bool>* stop_flag_ = nullptr;
};

}  // namespace cs::kiosk
