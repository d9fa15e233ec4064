// Staff mode: the PIN typed on the staff pad (constant-time check, 5 tries then a 60 s lockout)
// and the staff screen's commands on the job queue (cancel, reprint, approve), with the job
// lines the staff screen shows.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

#include "firmware_host/kiosk_config.h"
#include "firmware_host/printer_service.h"
#include "session/session_ui.h"

namespace cs::kiosk {

class StaffConsole {
 public:
  StaffConsole(const KioskConfig& config, PrinterService& printer)
      : config_(config), printer_(printer) {}

  // Whether `pin` opens staff mode; otherwise `message` is the line for the screen.
  bool check_pin(const std::string& pin, std::string* message);
  // Carries out a staff command; the line for the staff screen ("" for exit).
  std::string run(const StaffCommand& command);
  // The staff screen's job lines, newest first, with each job's toy checks and, for a filament
  // printer, its filament preview.
  void fill_view(SessionView& view) const;
  // The last thing staff should know that no job shows (a build refused for the printer's
  // build volume), for the status line; thread-safe.
  void set_note(std::string note);
  std::string note() const;

 private:
  const KioskConfig& config_;
  PrinterService& printer_;
  mutable std::mutex note_mutex_;
  std::string note_;  // under note_mutex_
  int pin_failures_ = 0;
  std::chrono::steady_clock::time_point pin_locked_until_{};
};

}  // namespace cs::kiosk
