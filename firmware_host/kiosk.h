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
#include "printer_link/job_queue.h"

namespace cs::kiosk {

// Input of a headless session. Until the camera and touch UI exist, the "camera" is the
// rectified drawing file and the "touch script" is the finished annotation file.
struct SimulatedSession {
  std::string drawing;         // PNG, becomes the session's drawing.png
  std::string annotations;     // becomes annotations.json
  std::string prebuilt_model;  // non-empty: used as build/creature.3mf instead of a build
};

struct SessionOutcome {
  bool queued = false;  // a print job exists for the session
  std::string session_id, claim_code, message;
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

  SessionOutcome run_session(const SimulatedSession& input);
  // Waits until no job is queued, sending, sent or printing (or the timeout).
  bool wait_until_idle(std::chrono::milliseconds timeout);
  std::optional<printer::Job> job(int64_t id) const;
  std::vector<printer::Job> jobs() const;
  std::string status_line() const;
  int purge_expired();

  void heartbeat() { heartbeat_ = std::chrono::steady_clock::now().time_since_epoch().count(); }
  std::chrono::steady_clock::time_point last_heartbeat() const {
    return std::chrono::steady_clock::time_point(
        std::chrono::steady_clock::duration(heartbeat_.load()));
  }
  // What start() found and did about an unfinished session ("" if none).
  const std::string& restore_note() const { return restore_note_; }

 private:
  bool step(SessionMachine& machine, SessionRecord& record, SessionState to);
  SessionOutcome queue_print(SessionMachine& machine, SessionRecord& record);
  void restore_session();
  void printer_loop();

  KioskConfig config_;
  std::unique_ptr<printer::JobQueue> queue_;  // the session thread's connection
  mutable std::mutex queue_mutex_;
  std::thread printer_thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> printer_ready_{false};
  mutable std::mutex status_mutex_;
  std::string printer_status_ = "printer: starting";
  std::atomic<std::chrono::steady_clock::rep> heartbeat_{0};
  std::string restore_note_;
};

}  // namespace cs::kiosk
