// The kiosk: one session at a time on a screen (SessionDriver), the print queue and the printer
// (PrinterService), the camera (CameraService) and staff mode (StaffConsole), put together
// over the hardware it is given (KioskDeps). docs/architecture.md has the picture.
#pragma once

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/camera_service.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/kiosk_deps.h"
#include "firmware_host/printer_service.h"
#include "firmware_host/session_driver.h"
#include "firmware_host/staff_console.h"
#include "printer_link/job_queue.h"
#include "session/session_ui.h"

namespace cs::kiosk {

class Kiosk {
 public:
  Kiosk(KioskConfig config, KioskDeps deps);
  ~Kiosk();
  Kiosk(const Kiosk&) = delete;
  Kiosk& operator=(const Kiosk&) = delete;

  // Opens the queue (recovering it after a crash), restores an unfinished session and
  // starts the printer thread.
  bool start(std::string* error);
  void stop();

  // One session, driven by `ui` (SessionDriver::run).
  SessionOutcome run_session(SessionUi& ui, const SessionInputs& input) {
    return sessions_.run(ui, input);
  }
  // Waits until no job is queued, sending, sent or printing (or the timeout).
  bool wait_until_idle(std::chrono::milliseconds timeout);
  std::optional<printer::Job> job(int64_t id) const { return printer_.job(id); }
  std::vector<printer::Job> jobs() const { return printer_.jobs(); }
  std::string status_line() const;
  int purge_expired();

  // Opens the configured camera and loads its calibration (CameraService::open). A missing
  // camera is not an error of the kiosk: camera_status() says why, sessions stay on attract
  // with kCameraRestingMessage, and every touch on attract tries to open it again.
  bool open_camera() { return camera_.open(); }
  std::string camera_status() const { return camera_.status(); }

  // A session waiting on the UI ends (as if the UI had gone) once `*flag` is true: the
  // daemon's SIGTERM handler sets it.
  void set_stop_flag(const std::atomic<bool>* flag) { sessions_.set_stop_flag(flag); }

  void heartbeat() { heartbeat_ = std::chrono::steady_clock::now().time_since_epoch().count(); }
  std::chrono::steady_clock::time_point last_heartbeat() const {
    return std::chrono::steady_clock::time_point(
        std::chrono::steady_clock::duration(heartbeat_.load()));
  }
  // What start() found and did about an unfinished session ("" if none).
  const std::string& restore_note() const { return restore_note_; }

 private:
  const KioskConfig config_;
  PrinterService printer_;
  CameraService camera_;
  StaffConsole staff_;
  SessionDriver sessions_;
  std::atomic<std::chrono::steady_clock::rep> heartbeat_{0};
  std::string restore_note_;
};

}  // namespace cs::kiosk
