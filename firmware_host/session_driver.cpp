#include "firmware_host/session_driver.h"

#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/kiosk_log.h"
#include "firmware_host/pipeline_worker.h"
#include "firmware_host/print_fit.h"
#include "pipeline/capture/photo_io.h"
#include "pipeline/io/annotations.h"

namespace cs::kiosk {
namespace fs = std::filesystem;

namespace {
int64_t now_s() { return static_cast<int64_t>(std::time(nullptr)); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string hh_mm(int64_t t) {
  const std::time_t tt = static_cast<std::time_t>(t);
  std::tm local{};
  localtime_r(&tt, &local);
  char b[8];
  std::strftime(b, sizeof b, "%H:%M", &local);
  return b;
}

int64_t start_of_today() {
  std::time_t t = std::time(nullptr);
  std::tm local{};
  localtime_r(&t, &local);
  local.tm_hour = local.tm_min = local.tm_sec = 0;
  return static_cast<int64_t>(std::mktime(&local));
}
}  // namespace

// The session being driven: its screen, its inputs, where it is and what it came to.
struct SessionDriver::Session {
  SessionUi& ui;
  const SessionInputs& input;
  bool use_camera;
  SessionMachine machine;
  SessionRecord record;
  SessionOutcome out;
  std::string dir;
};

SessionDriver::SessionDriver(const KioskConfig& config, PrinterService& printer,
                             CameraService& camera, StaffConsole& staff,
                             std::function<void()> heartbeat)
    : config_(config),
      printer_(printer),
      camera_(camera),
      staff_(staff),
      heartbeat_(std::move(heartbeat)) {}

bool SessionDriver::step(SessionMachine& machine, SessionRecord& record, SessionState to) {
  if (!machine.transition(to)) return false;
  record.state = to;
  record.updated = now_s();
  heartbeat_();
  std::string error;
  save_session(config_.state_dir, record, &error);  // a failed autosave costs only resume
  return true;
}

UiAction SessionDriver::wait_for_action(SessionUi& ui, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    heartbeat_();
    if (stop_flag_ && stop_flag_->load()) return UiAction::kEnd;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) return UiAction::kNone;
    const UiAction a = ui.next_action(std::min(left, std::chrono::milliseconds(200)));
    if (a != UiAction::kNone) return a;
  }
}

bool SessionDriver::wait_on_attract(SessionUi& ui, bool use_camera, SessionOutcome& out) {
  SessionMachine machine;
  ui.set_view(view_of(nullptr, SessionState::kAttract));
  ui.show(SessionState::kAttract, "");
  for (;;) {  // attract: the session starts with a touch
    const UiAction a = wait_for_action(ui, std::chrono::seconds(config_.idle_timeout_s));
    if (a == UiAction::kEnd) return false;
    if (a == UiAction::kStaffPin) {
      std::string message;
      if (staff_.check_pin(ui.take_pin(), &message)) {
        staff_screen(ui, machine, nullptr);
      } else {
        out.message = message;
      }
      ui.set_view(view_of(nullptr, SessionState::kAttract));
      ui.show(SessionState::kAttract, message);
      continue;
    }
    if (a != UiAction::kTouch) continue;
    if (use_camera && !camera_.open()) {  // no session without a camera
      out.message = kCameraRestingMessage;
      ui.show(SessionState::kAttract, kCameraRestingMessage);
      continue;
    }
    return true;
  }
}

// Every screen change: the view, the screen; the viewfinder runs on capture only.
void SessionDriver::enter(Session& s, SessionState to, const std::string& message) {
  if (to != SessionState::kCapture) camera_.stop_viewfinder();
  s.ui.set_view(view_of(&s.record, to));
  s.ui.show(to, message);
  if (!message.empty()) s.out.message = message;
  if (to == SessionState::kCapture && s.use_camera) camera_.start_viewfinder(s.ui);
}

// A move along the graph (autosaved), then its screen; nothing for a move the graph refuses.
void SessionDriver::go(Session& s, SessionState to, const std::string& message) {
  if (step(s.machine, s.record, to)) enter(s, to, message);
}

SessionOutcome SessionDriver::run(SessionUi& ui, const SessionInputs& input) {
  Session s{ui, input, input.drawing.empty(), SessionMachine(), SessionRecord(), {}, {}};
  const bool resumed = resume_.has_value();
  if (resumed) {  // the session a restart interrupted, on the screen it was on
    s.record = *resume_;
    resume_.reset();
    s.machine = SessionMachine(s.record.state);
  } else {
    if (!wait_on_attract(ui, s.use_camera, s.out)) return s.out;
    s.record.id = new_session_id();
    s.record.created = s.record.updated = now_s();
  }
  s.out.session_id = s.record.id;
  s.out.started = true;
  s.dir = session_dir(config_.state_dir, s.record.id);
  if (!resumed) {
    go(s, SessionState::kCapture, "");
  } else if (s.machine.state() == SessionState::kCapture && s.use_camera && !camera_.open()) {
    go(s, SessionState::kAttract, kCameraRestingMessage);
  } else {
    enter(s, s.machine.state(), "");
  }
  while (s.machine.state() != SessionState::kAttract) {
    const SessionState state = s.machine.state();
    if (state == SessionState::kBuild) {
      on_build(s);
      continue;
    }
    if (state == SessionState::kPrint) {
      on_print(s);
      continue;
    }
    const UiAction a = wait_for_action(
        ui, std::chrono::seconds(state == SessionState::kTicket ? config_.ticket_timeout_s
                                                                : config_.idle_timeout_s));
    if (a == UiAction::kNone || a == UiAction::kEnd) {  // idle, or nobody left to touch it
      go(s, SessionState::kAttract, "");
      break;
    }
    if (a == UiAction::kStaffPin) {  // the staff gesture and PIN, on any screen but build
      on_staff_pin(s);
      continue;
    }
    if (state == SessionState::kCapture) on_capture(s, a);
    if (state == SessionState::kAnnotate) on_annotate(s, a);
    if (state == SessionState::kPreview) on_preview(s, a);
    if (state == SessionState::kTicket) on_ticket(s, a);
  }
  camera_.stop_viewfinder();
  s.out.final_state = s.machine.state();
  return s.out;
}

void SessionDriver::on_build(Session& s) {
  std::string error;
  if (build_model(s.record, &error)) {
    go(s, SessionState::kPreview, "");
  } else {
    go(s, SessionState::kAnnotate, "we could not build your creature: " + error);
  }
}

void SessionDriver::on_print(Session& s) {
  const SessionOutcome printed = queue_print(s.machine, s.record);
  s.out.queued = printed.queued;
  s.out.job_id = printed.job_id;
  s.out.claim_code = printed.claim_code;
  enter(s, s.machine.state(), printed.message);
}

void SessionDriver::on_capture(Session& s, UiAction a) {
  if (a == UiAction::kCancel) go(s, SessionState::kAttract, "");
  if (a != UiAction::kShutter) return;
  std::string error;
  if (!s.use_camera) {  // the rectified drawing given instead of a camera (soak, faults)
    if (copy_file_atomic(s.input.drawing, s.dir + "/drawing.png", &error))
      go(s, SessionState::kAnnotate, "");
    else
      enter(s, SessionState::kCapture, "the camera did not work, try again: " + error);
  } else if (camera_.take_still(s.dir, &error, heartbeat_)) {
    go(s, SessionState::kAnnotate, "");
  } else {
    enter(s, SessionState::kCapture, error);  // stay on capture: the child tries again
  }
}

void SessionDriver::on_annotate(Session& s, UiAction a) {
  if (a == UiAction::kCancel) go(s, SessionState::kAttract, "");
  if (a == UiAction::kRetake) go(s, SessionState::kCapture, "");
  if (a != UiAction::kMakeIt) return;
  std::string error;
  if (save_annotations(s.ui, s.dir, s.input, &error))
    go(s, SessionState::kBuild, "");
  else
    enter(s, SessionState::kAnnotate, error);
}

void SessionDriver::on_preview(Session& s, UiAction a) {
  if (a == UiAction::kChange) go(s, SessionState::kAnnotate, "");
  if (a == UiAction::kPrint) go(s, SessionState::kPrint, "");
}

void SessionDriver::on_ticket(Session& s, UiAction a) {
  if (a == UiAction::kDone) go(s, SessionState::kAttract, "");
}

void SessionDriver::on_staff_pin(Session& s) {
  const SessionState state = s.machine.state();
  std::string message;
  if (staff_.check_pin(s.ui.take_pin(), &message)) {
    staff_screen(s.ui, s.machine, &s.record);
    enter(s, s.machine.state(), "");
  } else {
    enter(s, state, message);
  }
}

SessionOutcome SessionDriver::queue_print(SessionMachine& machine, SessionRecord& record) {
  SessionOutcome out;
  out.session_id = record.id;
  out.started = true;
  const std::string dir = session_dir(config_.state_dir, record.id);
  // The 3MF for an IPP printer, the sliced G-code for a filament printer.
  const std::string model = print_document(config_, dir + "/build");
  auto refuse = [&](std::string message) {
    out.message = std::move(message);
    step(machine, record, SessionState::kPreview);
    out.final_state = machine.state();
    return out;
  };
  return printer_.with_queue([&](printer::JobQueue& queue) {
    if (config_.print_daily_cap > 0 &&
        queue.jobs_created_since(start_of_today()) >= config_.print_daily_cap)
      return refuse("daily print limit reached");
    if (record.claim_code.empty()) record.claim_code = make_claim_code();
    // A duplicate is the session's job already in the queue: queued all the same.
    const auto queued =
        queue.enqueue(record.id, record.claim_code, model, !config_.print_staff_approval);
    // Disk full or similar: the session keeps its model; the child is told to ask staff.
    if (!queued) return refuse("could not queue the print: " + queued.error().message);
    record.job_id = queued->job_id;
    out.queued = true;
    out.job_id = queued->job_id;
    out.claim_code = record.claim_code;
    store_job_details(queue, queued->job_id, dir + "/build");
    out.message = write_ticket(queue, record, dir);
    log_line("session " + record.id + " claim " + record.claim_code + " job " +
             std::to_string(queued->job_id) + " queued, print height " +
             std::to_string(record.print_height_mm > 0 ? record.print_height_mm
                                                       : config_.print_height_mm) +
             " mm");
    step(machine, record, SessionState::kTicket);
    out.final_state = machine.state();
    return out;
  });
}

void SessionDriver::store_job_details(printer::JobQueue& queue, int64_t job_id,
                                      const std::string& build) {
  const std::string job = "job " + std::to_string(job_id) + ": ";
  std::string error;
  if (config_.printer_driver == "marlin") {
    // The slicer's estimates go with the job: they time this ticket and the tickets behind it.
    if (auto estimate = read_slice_estimate(build, &error)) {
      if (const auto stored = queue.set_estimates(job_id, estimate->print_time_s,
                                                  estimate->filament_g, estimate->filament_mm);
          !stored)
        log_line(job + "estimates not stored: " + stored.error().message);
    } else {
      log_line(job + error);
    }
    error.clear();
  }
  // What the build found about the toy, for the staff screen and the print ticket (a plinth:
  // no printer-made base under it).
  if (auto toy = read_toy_checks(build, &error)) {
    if (const auto stored = queue.set_toy_checks(job_id, *toy); !stored)
      log_line(job + "toy checks not stored: " + stored.error().message);
  } else {
    log_line(job + error);
  }
}

// ticket.json, its QR code and thumbnail; "" or what went wrong.
std::string SessionDriver::write_ticket(printer::JobQueue& queue, const SessionRecord& record,
                                        const std::string& dir) {
  ClaimTicket ticket{record.claim_code, record.job_id, 0, queue.jobs_ahead_of(record.job_id)};
  if (!make_claim_ticket(queue, record.job_id, now_s(), config_.print_minutes_per_job, &ticket))
    ticket.ready_at =
        expected_ready_time(now_s(), ticket.jobs_ahead, config_.print_minutes_per_job);
  std::string error;
  if (!write_claim_ticket(dir, ticket, dir + "/drawing.png", &error)) return error;
  if (record.print_height_mm > 0) {
    // The height it is printed at (the build volume may have scaled it down).
    nlohmann::json t = nlohmann::json::parse(read_text(dir + "/ticket.json"), nullptr, false);
    if (t.is_object()) {
      t["print_height_mm"] = record.print_height_mm;
      write_file_atomic(dir + "/ticket.json", t.dump(2) + "\n", &error);
    }
  }
  return "";
}

bool SessionDriver::run_worker(const SessionRecord& record, double height_mm,
                               std::string* message) {
  const std::string dir = session_dir(config_.state_dir, record.id);
  std::error_code ec;
  fs::remove_all(dir + "/build", ec);  // a re-build never prints an older model
  BuildRequest req;
  req.command = config_.pipeline_command;
  req.drawing = dir + "/drawing.png";
  req.annotations = dir + "/annotations.json";
  req.out_dir = dir + "/build";
  req.print_height_mm = height_mm;
  req.print = print_profile_request(config_);  // --printer (and its colour settings)
  req.threads = config_.pipeline_threads;
  req.timeout = std::chrono::seconds(config_.build_timeout_s);
  req.log_path = dir + "/build.log";
  req.on_wait = heartbeat_;
  req.filament = filament_slice_request(config_);  // a filament printer: paint and slice too
  const BuildResult result = run_build(req);
  for (const std::string& warning : result.warnings)
    log_line("session " + record.id + ": " + warning + " (the print goes on)");
  *message = result.message;
  return result.outcome == BuildResult::kBuilt;
}

bool SessionDriver::build_model(SessionRecord& record, std::string* message) {
  record.print_height_mm = 0;
  double height = config_.print_height_mm;
  if (!run_worker(record, height, message)) return false;
  const std::array<double, 3> volume = printer_.build_volume();
  const std::string build = session_dir(config_.state_dir, record.id) + "/build";
  if (volume[0] <= 0 || volume[1] <= 0 || volume[2] <= 0) {
    record.print_height_mm = height;
    return true;
  }
  auto refuse = [&](const std::string& staff_reason) {
    log_line("session " + record.id + ": build volume: " + staff_reason);
    staff_.set_note("session " + record.id.substr(0, 8) + " refused: " + staff_reason);
    std::error_code ec;
    fs::remove_all(build, ec);
    *message = "it is too big for our printer, please ask staff";
    return false;
  };
  std::string error;
  auto extent = read_model_extent(build + "/creature.3mf", &error);
  if (!extent) {
    *message = "the model could not be read (" + error + ")";
    return false;
  }
  const PrintFit fit = fit_print_height(*extent, height, volume, config_.print_min_height_mm);
  if (!fit.fits) return refuse(fit.staff_reason);
  if (fit.scaled) {
    log_line("session " + record.id + ": build volume: scaled from " + std::to_string(height) +
             " to " + std::to_string(fit.height_mm) + " mm");
    height = fit.height_mm;
    if (!run_worker(record, height, message)) return false;
    extent = read_model_extent(build + "/creature.3mf", &error);
    // The height was computed from the first build; the new model must fit as it is.
    const PrintFit again = fit_print_height(extent.value_or(ModelExtent{{1e9, 1e9, 1e9}}), height,
                                            volume, config_.print_min_height_mm);
    if (!extent || !again.fits || again.scaled)
      return refuse("the model rebuilt at " + std::to_string(height) +
                    " mm still does not fit: " + (extent ? again.staff_reason : error));
  }
  record.print_height_mm = height;
  return true;
}

bool SessionDriver::save_annotations(SessionUi& ui, const std::string& dir,
                                     const SessionInputs& input, std::string* child_message) {
  std::string error;
  std::optional<Annotations> made = ui.take_annotations();
  if (!made) {  // a UI that makes none: the given file
    if (!input.annotations.empty() &&
        copy_file_atomic(input.annotations, dir + "/annotations.json", &error))
      return true;
    *child_message = "could not save your marks: " + (error.empty() ? "none were made" : error);
    return false;
  }
  const auto size = capture::probe_image_size(read_text(dir + "/drawing.png"));
  if (!size) {
    *child_message = "could not save your marks: the drawing is missing";
    return false;
  }
  const std::string text = write_annotations(*made);
  AnnotationLoadOptions options;
  options.drawing_size = Eigen::Vector2i(size->width, size->height);
  const AnnotationLoadResult checked = parse_annotations(text, options);
  if (!checked.ok()) {
    log_line("annotations refused: " + format_problem("annotations", checked.problems.front()));
    *child_message = "Those marks do not make a creature yet: " + checked.problems.front().message;
    return false;
  }
  if (!write_file_atomic(dir + "/annotations.json", text, &error)) {
    *child_message = "could not save your marks: " + error;
    return false;
  }
  return true;
}

SessionView SessionDriver::view_of(const SessionRecord* record, SessionState state) const {
  SessionView v;
  if (state == SessionState::kStaff) staff_.fill_view(v);
  if (!record || record->id.empty() || state == SessionState::kAttract) return v;
  std::error_code ec;
  auto existing = [&](const std::string& path) {
    return fs::exists(path, ec) ? fs::absolute(path, ec) : fs::path();
  };
  const std::string dir = session_dir(config_.state_dir, record->id);
  v.session_id = record->id;
  v.session_dir = fs::absolute(dir, ec);
  if (state != SessionState::kCapture) v.drawing = existing(dir + "/drawing.png");
  v.annotations = existing(dir + "/annotations.json");
  v.model = existing(dir + "/build/creature.glb");
  v.preview_image = existing(dir + "/build/preview.png");
  if (config_.printer_driver == "marlin")
    v.filament_preview = read_filament_preview(dir + "/build");
  v.claim_code = record->claim_code;
  if (state == SessionState::kTicket) {
    v.ticket_qr = existing(dir + "/ticket_qr.png");
    const nlohmann::json t = nlohmann::json::parse(read_text(dir + "/ticket.json"), nullptr, false);
    if (t.is_object() && t.contains("ready_at") && t["ready_at"].is_number_integer())
      v.ready_time = hh_mm(t["ready_at"].get<int64_t>());
  }
  return v;
}

void SessionDriver::staff_screen(SessionUi& ui, SessionMachine& machine, SessionRecord* record) {
  camera_.stop_viewfinder();
  auto enter_state = [&](SessionState to) {
    if (record) return step(machine, *record, to);
    return machine.transition(to).has_value();
  };
  if (!enter_state(SessionState::kStaff)) return;
  std::string message;
  for (;;) {
    ui.set_view(view_of(record, SessionState::kStaff));
    ui.show(SessionState::kStaff, message);
    UiAction a = UiAction::kNone;
    do {
      a = wait_for_action(ui, std::chrono::seconds(config_.idle_timeout_s));
    } while (a != UiAction::kNone && a != UiAction::kEnd && a != UiAction::kStaffCommand);
    if (a != UiAction::kStaffCommand) break;  // idle or gone: staff mode never stays open
    const StaffCommand command = ui.take_staff_command();
    if (command.verb == StaffCommand::Verb::kExit) break;
    message = staff_.run(command);
  }
  log_line("staff mode left");
  enter_state(SessionState::kAttract);
}

std::string SessionDriver::restore() {
  auto record = find_unfinished_session(config_.state_dir);
  if (!record) return "";
  const std::string dir = session_dir(config_.state_dir, record->id);
  std::string note = "restored session " + record->id + " from " + to_string(record->state);
  SessionMachine machine(record->state);
  const bool has_drawing = fs::exists(dir + "/drawing.png");
  const bool has_model = fs::exists(print_document(config_, dir + "/build"));
  if (record->state == SessionState::kBuild) {
    // The worker died with the daemon: back to annotate, the child presses "make it" again.
    step(machine, *record, SessionState::kAnnotate);
  }
  if (record->state == SessionState::kPrint && has_model) {
    // The child pressed "print": queue it (dedupe: never a second job), then the ticket.
    SessionOutcome out = queue_print(machine, *record);
    note += out.queued ? ", job " + std::to_string(out.job_id) : ", " + out.message;
    step(machine, *record, SessionState::kAttract);  // the ticket is written
    return note;
  }
  // capture, annotate and preview resume on their screen in the next session (the UI's idle
  // timeout ends them if nobody is there), as long as their files are there.
  const bool resumable = record->state == SessionState::kCapture ||
                         (record->state == SessionState::kAnnotate && has_drawing) ||
                         (record->state == SessionState::kPreview && has_model);
  if (resumable) {
    resume_ = *record;
    return note + ", resumed on " + std::string(to_string(record->state));
  }
  step(machine, *record, SessionState::kAttract);
  return note;
}

}  // namespace cs::kiosk
