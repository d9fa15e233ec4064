#include "firmware_host/staff_console.h"

#include <algorithm>

#include "firmware_host/kiosk_log.h"
#include "firmware_host/pipeline_worker.h"

namespace cs::kiosk {
namespace fs = std::filesystem;
using printer::JobState;

namespace {
constexpr int kPinTries = 5;  // wrong PINs in a row before the lockout
constexpr auto kPinLockout = std::chrono::seconds(60);

std::string job_line(const printer::Job& j) {
  std::string line = std::to_string(j.id) + " " + j.claim_code + " " + printer::to_string(j.state);
  if (!j.approved && j.state == JobState::kQueued) line += " (waiting for approval)";
  if (j.reprint_of) line += " (reprint of " + std::to_string(j.reprint_of) + ")";
  if (!j.message.empty()) line += " - " + j.message;
  return line;
}
}  // namespace

bool StaffConsole::check_pin(const std::string& pin, std::string* message) {
  const auto now = std::chrono::steady_clock::now();
  if (config_.staff_pin_hash.empty()) {
    *message = "Staff mode is off";
    return false;
  }
  if (now < pin_locked_until_) {
    const auto left = std::chrono::duration_cast<std::chrono::seconds>(pin_locked_until_ - now);
    *message = "Too many wrong PINs: try again in " + std::to_string(left.count() + 1) + " s";
    return false;
  }
  if (verify_staff_pin(config_.staff_pin_hash, pin)) {  // constant-time compare inside
    pin_failures_ = 0;
    log_line("staff mode entered");
    return true;
  }
  if (++pin_failures_ >= kPinTries) {
    pin_failures_ = 0;
    pin_locked_until_ = now + kPinLockout;
    log_line("staff PIN: " + std::to_string(kPinTries) + " wrong tries, locked for " +
             std::to_string(kPinLockout.count()) + " s");
    *message = "Too many wrong PINs: staff mode is locked for " +
               std::to_string(kPinLockout.count()) + " s";
  } else {
    *message = "Wrong PIN";
  }
  return false;
}

std::string StaffConsole::run(const StaffCommand& command) {
  if (command.verb == StaffCommand::Verb::kExit) return "";
  const std::string id = std::to_string(command.job_id);
  std::string done;
  const auto r =
      printer_.with_queue([&](printer::JobQueue& queue) -> cs::Expected<void, printer::QueueError> {
        switch (command.verb) {
          case StaffCommand::Verb::kReprint: {
            const auto reprinted = queue.reprint(command.job_id);
            if (!reprinted) return cs::Unexpected(reprinted.error());
            done = "job " + id + " reprinted as job " + std::to_string(*reprinted);
            return {};
          }
          case StaffCommand::Verb::kApprove:
            done = "job " + id + " approved";
            return queue.approve(command.job_id);
          default: {
            // As --staff-cancel: queued and interrupted jobs end at once; a job at the printer
            // is marked, and the printer thread cancels it there.
            auto requested = queue.request_cancel(command.job_id);
            const auto job = queue.get(command.job_id);
            done = "job " + id +
                   (job && job->state == JobState::kCancelled ? " cancelled" : " cancel requested");
            return requested;
          }
        }
      });
  const std::string message = r ? done : "job " + id + ": " + r.error().message;
  log_line("staff: " + message);
  return message;
}

void StaffConsole::fill_view(SessionView& view) const {
  std::vector<printer::Job> all = printer_.jobs();
  std::reverse(all.begin(), all.end());  // newest first
  for (const auto& j : all) {
    view.staff_jobs.push_back(job_line(j));
    view.staff_job_toys.push_back(j.toy);
    std::optional<FilamentPreview> preview;
    if (config_.printer_driver == "marlin" && !j.model_path.empty())
      preview = read_filament_preview(fs::path(j.model_path).parent_path().string());
    view.staff_job_previews.push_back(preview);
  }
}

void StaffConsole::set_note(std::string note) {
  std::lock_guard lock(note_mutex_);
  note_ = std::move(note);
}

std::string StaffConsole::note() const {
  std::lock_guard lock(note_mutex_);
  return note_;
}

}  // namespace cs::kiosk
