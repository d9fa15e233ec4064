#include "firmware_host/kiosk.h"

#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/pipeline_worker.h"
#include "printer_link/fake_usb_backend.h"
#include "printer_link/print_spooler.h"

namespace cs::kiosk {
namespace fs = std::filesystem;
using printer::JobState;

namespace {
int64_t now_s() { return static_cast<int64_t>(std::time(nullptr)); }

int64_t start_of_today() {
  std::time_t t = std::time(nullptr);
  std::tm local{};
  localtime_r(&t, &local);
  local.tm_hour = local.tm_min = local.tm_sec = 0;
  return static_cast<int64_t>(std::mktime(&local));
}

// "HOST:PORT[,delay_ms=N]": the fake printer's IPP peer and an optional slow link.
std::shared_ptr<printer::UsbBackend> make_backend(const KioskConfig& c) {
  if (c.printer_backend != "fake") return printer::create_usb_backend(c.printer_backend);
  std::string peer = c.printer_fake_options;
  int delay_ms = 0;
  if (const auto comma = peer.find(','); comma != std::string::npos) {
    const std::string opt = peer.substr(comma + 1);
    if (opt.rfind("delay_ms=", 0) == 0) delay_ms = std::atoi(opt.c_str() + 9);
    peer.resize(comma);
  }
  const auto colon = peer.rfind(':');
  auto backend = std::make_shared<printer::FakeUsbBackend>();
  if (colon == std::string::npos) return backend;
  auto fake = std::make_shared<printer::FakePrinter>(peer.substr(0, colon),
                                                     std::atoi(peer.c_str() + colon + 1));
  fake->set_write_delay(std::chrono::milliseconds(delay_ms));
  backend->add_printer(fake);
  return backend;
}
}  // namespace

Kiosk::Kiosk(KioskConfig config) : config_(std::move(config)) { heartbeat(); }

Kiosk::~Kiosk() { stop(); }

bool Kiosk::start(std::string* error) {
  std::error_code ec;
  fs::create_directories(sessions_dir(config_.state_dir), ec);
  fs::create_directories(config_.state_dir + "/run", ec);
  if (ec) {
    if (error) *error = "cannot create " + config_.state_dir + ": " + ec.message();
    return false;
  }
  queue_ = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite", error);
  if (!queue_) return false;
  queue_->recover_after_restart();  // a job left in `sending` becomes interrupted
  restore_session();
  stopping_ = false;
  printer_thread_ = std::thread([this] { printer_loop(); });
  cancel_thread_ = std::thread([this] { cancel_watch_loop(); });
  return true;
}

void Kiosk::stop() {
  stopping_ = true;
  if (printer_thread_.joinable()) printer_thread_.join();
  if (cancel_thread_.joinable()) cancel_thread_.join();
}

void Kiosk::cancel_watch_loop() {
  std::string error;
  auto queue = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite", &error);
  if (!queue) return;  // the printer thread reports the queue problem
  while (!stopping_) {
    {
      std::lock_guard lock(driver_mutex_);
      if (driver_) printer::PrintSpooler::abort_if_cancel_requested(*queue, *driver_);
    }
    for (int i = 0; i < 2 && !stopping_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void Kiosk::printer_loop() {
  std::string error;
  auto queue = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite", &error);
  auto backend = make_backend(config_);
  if (!queue || !backend) {
    std::lock_guard lock(status_mutex_);
    printer_status_ = "printer: cannot start (" +
                      (queue ? "no USB backend " + config_.printer_backend : error) + ")";
    return;
  }
  auto port = std::make_shared<printer::UsbPrinterPort>(backend, config_.state_dir + "/run",
                                                        config_.printer_usb_id);
  std::shared_ptr<printer::PrinterDriver> driver = printer::make_ipp_driver(port);
  {
    std::lock_guard lock(driver_mutex_);
    driver_ = driver;
  }
  printer::PrintSpooler spooler(*queue, *driver);
  while (!stopping_) {
    const auto step = spooler.step();
    {
      std::lock_guard lock(status_mutex_);
      printer_status_ = std::string("printer: ") + printer::to_string(spooler.condition()) +
                        (spooler.staff_message().empty() ? "" : " - " + spooler.staff_message());
    }
    const bool busy = step == printer::PrintSpooler::Step::kSent ||
                      step == printer::PrintSpooler::Step::kTracking ||
                      step == printer::PrintSpooler::Step::kFinished;
    for (int i = 0; i < (busy ? 2 : 5) && !stopping_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::lock_guard lock(driver_mutex_);
  driver_.reset();
}

bool Kiosk::step(SessionMachine& machine, SessionRecord& record, SessionState to) {
  std::string error;
  if (!machine.transition(to, &error)) return false;
  record.state = to;
  record.updated = now_s();
  heartbeat();
  save_session(config_.state_dir, record, &error);  // a failed autosave costs only resume
  return true;
}

SessionOutcome Kiosk::queue_print(SessionMachine& machine, SessionRecord& record) {
  SessionOutcome out;
  out.session_id = record.id;
  out.started = true;
  const std::string dir = session_dir(config_.state_dir, record.id);
  const std::string model = dir + "/build/creature.3mf";
  std::lock_guard lock(queue_mutex_);
  if (config_.print_daily_cap > 0 &&
      queue_->jobs_created_since(start_of_today()) >= config_.print_daily_cap) {
    out.message = "daily print limit reached";
    step(machine, record, SessionState::kPreview);
    out.final_state = machine.state();
    return out;
  }
  if (record.claim_code.empty()) record.claim_code = make_claim_code();
  printer::QueueResult r =
      queue_->enqueue(record.id, record.claim_code, model, !config_.print_staff_approval);
  if (r && r.code != printer::QueueResult::kDuplicate) {
    // Disk full or similar: the session keeps its model; the child is told to ask staff.
    out.message = "could not queue the print: " + r.message;
    step(machine, record, SessionState::kPreview);
    out.final_state = machine.state();
    return out;
  }
  record.job_id = r.job_id;
  out.queued = true;
  out.job_id = r.job_id;
  out.claim_code = record.claim_code;
  ClaimTicket ticket{record.claim_code, r.job_id, 0, queue_->jobs_ahead_of(r.job_id)};
  ticket.ready_at = expected_ready_time(now_s(), ticket.jobs_ahead, config_.print_minutes_per_job);
  std::string error;
  if (!write_claim_ticket(dir, ticket, dir + "/drawing.png", &error)) out.message = error;
  step(machine, record, SessionState::kTicket);
  out.final_state = machine.state();
  return out;
}

bool Kiosk::build_model(SessionRecord& record, std::string* message) {
  const std::string dir = session_dir(config_.state_dir, record.id);
  std::error_code ec;
  fs::remove_all(dir + "/build", ec);  // a re-build never prints an older model
  BuildRequest req;
  req.command = config_.pipeline_command;
  req.drawing = dir + "/drawing.png";
  req.annotations = dir + "/annotations.json";
  req.out_dir = dir + "/build";
  req.print_height_mm = config_.print_height_mm;
  req.threads = config_.pipeline_threads;
  req.timeout = std::chrono::seconds(config_.build_timeout_s);
  req.log_path = dir + "/build.log";
  req.on_wait = [this] { heartbeat(); };
  const BuildResult result = run_build(req);
  *message = result.message;
  return result.outcome == BuildResult::kBuilt;
}

UiAction Kiosk::wait_for_action(SessionUi& ui, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    heartbeat();
    if (stop_flag_ && stop_flag_->load()) return UiAction::kEnd;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return UiAction::kNone;
    const UiAction a = ui.next_action(std::min(left, std::chrono::milliseconds(200)));
    if (a != UiAction::kNone) return a;
  }
}

SessionOutcome Kiosk::run_session(SessionUi& ui, const SessionInputs& input) {
  SessionOutcome out;
  SessionMachine machine;
  SessionRecord record;
  const auto idle = std::chrono::seconds(config_.idle_timeout_s);
  const bool resumed = resume_.has_value();
  if (resumed) {  // the session a restart interrupted, on the screen it was on
    record = *resume_;
    resume_.reset();
    machine = SessionMachine(record.state);
  } else {
    ui.show(SessionState::kAttract, "");
    for (;;) {  // attract: the session starts with a touch
      const UiAction a = wait_for_action(ui, idle);
      if (a == UiAction::kEnd) return out;
      if (a == UiAction::kTouch) break;
    }
    record.id = new_session_id();
    record.created = record.updated = now_s();
  }
  out.session_id = record.id;
  out.started = true;
  const std::string dir = session_dir(config_.state_dir, record.id);
  auto go = [&](SessionState to, const std::string& message) {
    if (!step(machine, record, to)) return;
    if (!message.empty()) out.message = message;
    ui.show(to, message);
  };
  if (resumed)
    ui.show(machine.state(), "");
  else
    go(SessionState::kCapture, "");
  while (machine.state() != SessionState::kAttract) {
    const SessionState state = machine.state();
    std::string error;
    if (state == SessionState::kBuild) {
      if (build_model(record, &error)) {
        go(SessionState::kPreview, "");
      } else {
        go(SessionState::kAnnotate, "we could not build your creature: " + error);
      }
      continue;
    }
    if (state == SessionState::kPrint) {
      const SessionOutcome printed = queue_print(machine, record);
      out.queued = printed.queued;
      out.job_id = printed.job_id;
      out.claim_code = printed.claim_code;
      if (!printed.message.empty()) out.message = printed.message;
      ui.show(machine.state(), printed.message);
      continue;
    }
    const UiAction a = wait_for_action(
        ui, state == SessionState::kTicket ? std::chrono::seconds(config_.ticket_timeout_s) : idle);
    if (a == UiAction::kNone || a == UiAction::kEnd) {  // idle, or nobody left to touch it
      go(SessionState::kAttract, "");
      break;
    }
    switch (state) {
      case SessionState::kCapture:
        if (a == UiAction::kCancel) go(SessionState::kAttract, "");
        if (a != UiAction::kShutter) break;
        // The still: until the camera is wired in, the file camera's rectified drawing.
        if (copy_file_atomic(input.drawing, dir + "/drawing.png", &error))
          go(SessionState::kAnnotate, "");
        else
          ui.show(state, "the camera did not work, try again: " + error);
        break;
      case SessionState::kAnnotate:
        if (a == UiAction::kCancel) go(SessionState::kAttract, "");
        if (a == UiAction::kRetake) go(SessionState::kCapture, "");
        if (a != UiAction::kMakeIt) break;
        if (copy_file_atomic(input.annotations, dir + "/annotations.json", &error))
          go(SessionState::kBuild, "");
        else
          ui.show(state, "could not save your marks: " + error);
        break;
      case SessionState::kPreview:
        if (a == UiAction::kChange) go(SessionState::kAnnotate, "");
        if (a == UiAction::kPrint) go(SessionState::kPrint, "");
        break;
      case SessionState::kTicket:
        if (a == UiAction::kDone) go(SessionState::kAttract, "");
        break;
      default:
        break;  // a button that is not on this screen
    }
  }
  out.final_state = machine.state();
  return out;
}

void Kiosk::restore_session() {
  auto record = find_unfinished_session(config_.state_dir);
  if (!record) return;
  const std::string dir = session_dir(config_.state_dir, record->id);
  restore_note_ = "restored session " + record->id + " from " + to_string(record->state);
  SessionMachine machine(record->state);
  const bool has_drawing = fs::exists(dir + "/drawing.png");
  const bool has_model = fs::exists(dir + "/build/creature.3mf");
  if (record->state == SessionState::kBuild) {
    // The worker died with the daemon: back to annotate, the child presses "make it" again.
    step(machine, *record, SessionState::kAnnotate);
  }
  if (record->state == SessionState::kPrint && has_model) {
    // The child pressed "print": queue it (dedupe: never a second job), then the ticket.
    SessionOutcome out = queue_print(machine, *record);
    restore_note_ += out.queued ? ", job " + std::to_string(out.job_id) : ", " + out.message;
    step(machine, *record, SessionState::kAttract);  // the ticket is written
    return;
  }
  // capture, annotate and preview resume on their screen in the next session (the UI's
  // idle timeout ends them if nobody is there), as long as their files are there.
  const bool resumable = record->state == SessionState::kCapture ||
                         (record->state == SessionState::kAnnotate && has_drawing) ||
                         (record->state == SessionState::kPreview && has_model);
  if (resumable) {
    resume_ = *record;
    restore_note_ += ", resumed on " + std::string(to_string(record->state));
    return;
  }
  step(machine, *record, SessionState::kAttract);
}

bool Kiosk::wait_until_idle(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    bool active = false;
    for (const auto& j : jobs())
      active |= (j.state == JobState::kQueued && j.approved) || j.state == JobState::kSending ||
                j.state == JobState::kSent || j.state == JobState::kPrinting;
    if (!active) return true;
    heartbeat();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

std::optional<printer::Job> Kiosk::job(int64_t id) const {
  std::lock_guard lock(queue_mutex_);
  return queue_->get(id);
}

std::vector<printer::Job> Kiosk::jobs() const {
  std::lock_guard lock(queue_mutex_);
  return queue_->list();
}

std::string Kiosk::status_line() const {
  int active = 0;
  for (const auto& j : jobs()) active += !printer::job_state_final(j.state);
  std::lock_guard lock(status_mutex_);
  return printer_status_ + "; jobs waiting or printing: " + std::to_string(active);
}

int Kiosk::purge_expired() {
  std::set<std::string> active;  // their models are still needed by the printer
  for (const auto& j : jobs())
    if (!printer::job_state_final(j.state) && j.state != JobState::kInterrupted)
      active.insert(j.session);
  return purge_expired_sessions(config_.state_dir, config_.retention_hours, now_s(), active);
}

}  // namespace cs::kiosk
