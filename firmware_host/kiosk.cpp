#include "firmware_host/kiosk.h"

#include <ctime>
#include <filesystem>
#include <set>

#include "firmware_host/session_store.h"

namespace cs::kiosk {
namespace fs = std::filesystem;

Kiosk::Kiosk(KioskConfig config, KioskDeps deps)
    : config_(std::move(config)),
      printer_(config_, std::move(deps.printer_driver)),
      camera_(config_, std::move(deps.camera)),
      staff_(config_, printer_),
      sessions_(config_, printer_, camera_, staff_, [this] { heartbeat(); }) {
  heartbeat();
}

Kiosk::~Kiosk() { stop(); }

bool Kiosk::start(std::string* error) {
  std::error_code ec;
  fs::create_directories(sessions_dir(config_.state_dir), ec);
  fs::create_directories(config_.state_dir + "/run", ec);
  if (ec) {
    if (error) *error = "cannot create " + config_.state_dir + ": " + ec.message();
    return false;
  }
  if (!printer_.open_queue(error)) return false;
  restore_note_ = sessions_.restore();
  printer_.start_threads();
  return true;
}

void Kiosk::stop() {
  camera_.close();
  printer_.stop();
}

bool Kiosk::wait_until_idle(std::chrono::milliseconds timeout) {
  return printer_.wait_until_idle(timeout, [this] { heartbeat(); });
}

std::string Kiosk::status_line() const {
  int active = 0;
  for (const auto& j : jobs()) active += !printer::job_state_final(j.state);
  const std::string note = staff_.note();
  return printer_.status() + "; jobs waiting or printing: " + std::to_string(active) + "; " +
         camera_.status() + (note.empty() ? "" : "; " + note);
}

int Kiosk::purge_expired() {
  std::set<std::string> active;  // their models are still needed by the printer
  for (const auto& j : jobs())
    if (!printer::job_state_final(j.state) && j.state != printer::JobState::kInterrupted)
      active.insert(j.session);
  return purge_expired_sessions(config_.state_dir, config_.retention_hours,
                                static_cast<int64_t>(std::time(nullptr)), active);
}

}  // namespace cs::kiosk
