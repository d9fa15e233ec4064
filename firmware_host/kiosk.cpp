#include "firmware_host/kiosk.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/pipeline_worker.h"
#include "firmware_host/print_fit.h"
#include "pipeline/capture/capture.h"
#include "pipeline/capture/photo_io.h"
#include "pipeline/io/annotations.h"
#include "printer_link/fake_usb_backend.h"
#include "printer_link/filament_driver.h"
#include "printer_link/print_spooler.h"

namespace cs::kiosk {
namespace fs = std::filesystem;
using printer::JobState;

namespace {
int64_t now_s() { return static_cast<int64_t>(std::time(nullptr)); }

constexpr int kPinTries = 5;  // wrong PINs in a row before the lockout
constexpr auto kPinLockout = std::chrono::seconds(60);

// The journal: session ids, claim codes and job ids only, never file contents.
void log_line(const std::string& line) {
  std::fprintf(stderr, "creatureshop-kiosk: %s\n", line.c_str());
}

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
  stop_viewfinder();
  {
    std::lock_guard lock(camera_mutex_);
    if (camera_) camera_->close();
  }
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
  std::shared_ptr<printer::PrinterDriver> driver;
  if (config_.printer_driver == "marlin") {  // G-code over USB serial (CDC-ACM)
    printer::FilamentDriverOptions options;
    options.usb_id = config_.printer_usb_id;
    driver = printer::make_filament_driver(backend, options);
  } else {  // IPP over USB
    auto port = std::make_shared<printer::UsbPrinterPort>(backend, config_.state_dir + "/run",
                                                          config_.printer_usb_id);
    driver = printer::make_ipp_driver(port);
  }
  {
    std::lock_guard lock(driver_mutex_);
    driver_ = driver;
  }
  printer::PrintSpooler spooler(*queue, *driver);
  auto last_query = std::chrono::steady_clock::time_point{};
  bool have_volume = false;
  while (!stopping_) {
    const auto step = spooler.step();
    // The build volume (PWG 5100.21 printer-volume-supported) for the build's fit check:
    // asked once the printer answers, then every minute while it is idle.
    const auto now = std::chrono::steady_clock::now();
    if (step == printer::PrintSpooler::Step::kIdle &&
        now - last_query > (have_volume ? std::chrono::seconds(60) : std::chrono::seconds(2))) {
      last_query = now;
      printer::PrinterStatus status;
      if (!driver->query(&status)) {
        have_volume = true;
        std::lock_guard lock(status_mutex_);
        printer_volume_mm_ = {static_cast<double>(status.three_d.volume_x_mm),
                              static_cast<double>(status.three_d.volume_y_mm),
                              static_cast<double>(status.three_d.volume_z_mm)};
      }
    }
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
  // The 3MF for an IPP printer, the sliced G-code for a filament printer.
  const std::string model = print_document(config_, dir + "/build");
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
  std::string error;
  if (config_.printer_driver == "marlin") {
    // The slicer's estimates go with the job: they time this ticket and the tickets behind it.
    if (auto estimate = read_slice_estimate(dir + "/build", &error)) {
      if (printer::QueueResult e = queue_->set_estimates(
              r.job_id, estimate->print_time_s, estimate->filament_g, estimate->filament_mm))
        log_line("job " + std::to_string(r.job_id) + ": estimates not stored: " + e.message);
    } else {
      log_line("job " + std::to_string(r.job_id) + ": " + error);
    }
    error.clear();
  }
  // What the build found about the toy, for the staff screen and the print ticket (a plinth:
  // no printer-made base under it).
  if (auto toy = read_toy_checks(dir + "/build", &error)) {
    if (printer::QueueResult e = queue_->set_toy_checks(r.job_id, *toy))
      log_line("job " + std::to_string(r.job_id) + ": toy checks not stored: " + e.message);
  } else {
    log_line("job " + std::to_string(r.job_id) + ": " + error);
  }
  error.clear();
  ClaimTicket ticket{record.claim_code, r.job_id, 0, queue_->jobs_ahead_of(r.job_id)};
  if (!make_claim_ticket(*queue_, r.job_id, now_s(), config_.print_minutes_per_job, &ticket))
    ticket.ready_at =
        expected_ready_time(now_s(), ticket.jobs_ahead, config_.print_minutes_per_job);
  if (!write_claim_ticket(dir, ticket, dir + "/drawing.png", &error)) {
    out.message = error;
  } else if (record.print_height_mm > 0) {
    // The height it is printed at (the build volume may have scaled it down).
    nlohmann::json t = nlohmann::json::parse(read_text(dir + "/ticket.json"), nullptr, false);
    if (t.is_object()) {
      t["print_height_mm"] = record.print_height_mm;
      write_file_atomic(dir + "/ticket.json", t.dump(2) + "\n", &error);
    }
  }
  log_line("session " + record.id + " claim " + record.claim_code + " job " +
           std::to_string(r.job_id) + " queued, print height " +
           std::to_string(record.print_height_mm > 0 ? record.print_height_mm
                                                     : config_.print_height_mm) +
           " mm");
  step(machine, record, SessionState::kTicket);
  out.final_state = machine.state();
  return out;
}

bool Kiosk::run_worker(const SessionRecord& record, double height_mm, std::string* message) {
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
  req.on_wait = [this] { heartbeat(); };
  req.filament = filament_slice_request(config_);  // a filament printer: paint and slice too
  const BuildResult result = run_build(req);
  for (const std::string& warning : result.warnings)
    log_line("session " + record.id + ": " + warning + " (the print goes on)");
  *message = result.message;
  return result.outcome == BuildResult::kBuilt;
}

bool Kiosk::build_model(SessionRecord& record, std::string* message) {
  record.print_height_mm = 0;
  double height = config_.print_height_mm;
  if (!run_worker(record, height, message)) return false;
  const std::array<double, 3> volume = build_volume();
  const std::string model = session_dir(config_.state_dir, record.id) + "/build/creature.3mf";
  if (volume[0] > 0 && volume[1] > 0 && volume[2] > 0) {
    std::string error;
    auto extent = read_model_extent(model, &error);
    if (!extent) {
      *message = "the model could not be read (" + error + ")";
      return false;
    }
    const PrintFit fit = fit_print_height(*extent, height, volume, config_.print_min_height_mm);
    auto refuse = [&](const std::string& staff_reason) {
      log_line("session " + record.id + ": build volume: " + staff_reason);
      {
        std::lock_guard lock(status_mutex_);
        staff_note_ = "session " + record.id.substr(0, 8) + " refused: " + staff_reason;
      }
      std::error_code ec;
      fs::remove_all(session_dir(config_.state_dir, record.id) + "/build", ec);
      *message = "it is too big for our printer, please ask staff";
      return false;
    };
    if (!fit.fits) return refuse(fit.staff_reason);
    if (fit.scaled) {
      log_line("session " + record.id + ": build volume: scaled from " + std::to_string(height) +
               " to " + std::to_string(fit.height_mm) + " mm");
      height = fit.height_mm;
      if (!run_worker(record, height, message)) return false;
      extent = read_model_extent(model, &error);
      // The height was computed from the first build; the new model must fit as it is.
      const PrintFit again = fit_print_height(extent.value_or(ModelExtent{{1e9, 1e9, 1e9}}), height,
                                              volume, config_.print_min_height_mm);
      if (!extent || !again.fits || again.scaled)
        return refuse("the model rebuilt at " + std::to_string(height) +
                      " mm still does not fit: " + (extent ? again.staff_reason : error));
    }
  }
  record.print_height_mm = height;
  return true;
}

std::array<double, 3> Kiosk::build_volume() const {
  std::lock_guard lock(status_mutex_);
  if (printer_volume_mm_[0] > 0 && printer_volume_mm_[1] > 0 && printer_volume_mm_[2] > 0)
    return printer_volume_mm_;
  return {config_.printer_build_volume_mm[0], config_.printer_build_volume_mm[1],
          config_.printer_build_volume_mm[2]};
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
  const bool use_camera = input.drawing.empty();
  const bool resumed = resume_.has_value();
  if (resumed) {  // the session a restart interrupted, on the screen it was on
    record = *resume_;
    resume_.reset();
    machine = SessionMachine(record.state);
  } else {
    ui.set_view(view_of(nullptr, SessionState::kAttract));
    ui.show(SessionState::kAttract, "");
    for (;;) {  // attract: the session starts with a touch
      const UiAction a = wait_for_action(ui, idle);
      if (a == UiAction::kEnd) return out;
      if (a == UiAction::kStaffPin) {
        std::string message;
        if (check_staff_pin(ui.take_pin(), &message)) {
          staff_screen(ui, machine, nullptr);
        } else {
          out.message = message;
        }
        ui.set_view(view_of(nullptr, SessionState::kAttract));
        ui.show(SessionState::kAttract, message);
        continue;
      }
      if (a != UiAction::kTouch) continue;
      if (use_camera && !open_camera()) {  // no session without a camera
        out.message = kCameraRestingMessage;
        ui.show(SessionState::kAttract, kCameraRestingMessage);
        continue;
      }
      break;
    }
    record.id = new_session_id();
    record.created = record.updated = now_s();
  }
  out.session_id = record.id;
  out.started = true;
  const std::string dir = session_dir(config_.state_dir, record.id);
  // Every screen change: autosave, the view, the screen; the viewfinder runs on capture only.
  auto enter = [&](SessionState to, const std::string& message) {
    if (to != SessionState::kCapture) stop_viewfinder();
    ui.set_view(view_of(&record, to));
    ui.show(to, message);
    if (!message.empty()) out.message = message;
    if (to == SessionState::kCapture && use_camera) start_viewfinder(ui);
  };
  auto go = [&](SessionState to, const std::string& message) {
    if (step(machine, record, to)) enter(to, message);
  };
  if (resumed) {
    if (machine.state() == SessionState::kCapture && use_camera && !open_camera()) {
      go(SessionState::kAttract, kCameraRestingMessage);
    } else {
      enter(machine.state(), "");
    }
  } else {
    go(SessionState::kCapture, "");
  }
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
      enter(machine.state(), printed.message);
      continue;
    }
    const UiAction a = wait_for_action(
        ui, state == SessionState::kTicket ? std::chrono::seconds(config_.ticket_timeout_s) : idle);
    if (a == UiAction::kNone || a == UiAction::kEnd) {  // idle, or nobody left to touch it
      go(SessionState::kAttract, "");
      break;
    }
    if (a == UiAction::kStaffPin) {  // the staff gesture and PIN, on any screen but build
      std::string message;
      if (check_staff_pin(ui.take_pin(), &message)) {
        staff_screen(ui, machine, &record);
        enter(machine.state(), "");
      } else {
        enter(state, message);
      }
      continue;
    }
    switch (state) {
      case SessionState::kCapture:
        if (a == UiAction::kCancel) go(SessionState::kAttract, "");
        if (a != UiAction::kShutter) break;
        if (!use_camera) {  // the rectified drawing given instead of a camera (soak, faults)
          if (copy_file_atomic(input.drawing, dir + "/drawing.png", &error))
            go(SessionState::kAnnotate, "");
          else
            enter(state, "the camera did not work, try again: " + error);
        } else if (take_still(dir, &error)) {
          go(SessionState::kAnnotate, "");
        } else {
          enter(state, error);  // stay on capture: the child tries again
        }
        break;
      case SessionState::kAnnotate:
        if (a == UiAction::kCancel) go(SessionState::kAttract, "");
        if (a == UiAction::kRetake) go(SessionState::kCapture, "");
        if (a != UiAction::kMakeIt) break;
        if (save_annotations(ui, dir, input, &error))
          go(SessionState::kBuild, "");
        else
          enter(state, error);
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
  stop_viewfinder();
  out.final_state = machine.state();
  return out;
}

bool Kiosk::open_camera() {
  std::lock_guard lock(camera_mutex_);
  if (camera_ && (camera_->state() == camera::CameraState::kOpen ||
                  camera_->state() == camera::CameraState::kStreaming))
    return true;
  if (camera_) camera_->close();  // failed (unplugged): start over
  camera_.reset();
  camera::CameraConfig cc;
  cc.device = config_.camera_device;
  camera::CreateResult created = camera::create_camera(config_.camera_backend, cc);
  camera::Status status = created.status;
  if (created.source) status = created.source->open();
  if (!created.source || !status.ok()) {
    const std::string why = std::string(camera::errc_name(status.code)) + ": " + status.message;
    if (camera_status_.find(why) == std::string::npos) log_line("camera resting: " + why);
    camera_status_ = "camera: resting (" + why + ")";
    return false;
  }
  camera_ = std::move(created.source);
  std::string note;
  std::error_code ec;
  if (!calibration_ && !config_.camera_calibration.empty() &&
      fs::exists(config_.camera_calibration, ec)) {
    std::string error;
    calibration_ = capture::load_calibration(config_.camera_calibration, &error);
    if (!calibration_) note = ", calibration unreadable (" + error + ")";
  }
  camera_status_ = "camera: " + std::string(camera_->backend()) + " open" +
                   (calibration_ ? ", calibrated" : ", not calibrated") + note;
  log_line(camera_status_);
  return true;
}

std::string Kiosk::camera_status() const {
  std::lock_guard lock(camera_mutex_);
  return camera_status_;
}

void Kiosk::start_viewfinder(SessionUi& ui) {
  std::lock_guard lock(camera_mutex_);
  if (!camera_ || camera_->state() != camera::CameraState::kOpen) return;
  const camera::Status s = camera_->start_viewfinder(
      [&ui](const camera::Frame& frame) { ui.show_viewfinder(frame.image); });
  if (!s.ok()) log_line("viewfinder: " + s.message);
}

void Kiosk::stop_viewfinder() {
  std::lock_guard lock(camera_mutex_);
  if (camera_ && camera_->state() == camera::CameraState::kStreaming) camera_->stop_viewfinder();
}

bool Kiosk::take_still(const std::string& dir, std::string* child_message) {
  camera::StillResult still;
  {
    std::lock_guard lock(camera_mutex_);
    if (!camera_) {
      *child_message = kCameraRestingMessage;
      return false;
    }
    still = camera_->capture_still();
  }
  heartbeat();
  const std::string retry(capture::refusal_message(capture::Refusal::kUnreadable));
  if (!still.status.ok() || still.frame.image.empty()) {
    log_line("camera still failed: " + still.status.message);
    *child_message = retry;
    return false;
  }
  std::string error;
  if (!capture::write_png_atomic(dir + "/photo.png", still.frame.image, &error)) {
    log_line("cannot write the photo: " + error);
    *child_message = retry;
    return false;
  }
  // As `creatureshop capture` does: calibration, undistort, sheet, rectify, white balance.
  capture::CaptureOptions options;
  options.calibration = calibration_;
  capture::CaptureResult result;
  try {
    result = capture::capture_drawing(still.frame.image, options);
  } catch (...) {
    result.internal_error = "capture failed";
  }
  heartbeat();
  if (!result.internal_error.empty()) {
    log_line("capture: " + result.internal_error);
    *child_message = retry;
    return false;
  }
  if (!result.ok()) {
    log_line("capture refused: " + std::string(capture::refusal_name(result.refusal)) + " (" +
             result.detail + ")");
    *child_message = std::string(capture::refusal_message(result.refusal));
    return false;
  }
  if (!capture::write_png_atomic(dir + "/drawing.png", result.drawing, &error)) {
    log_line("cannot write the drawing: " + error);
    *child_message = retry;
    return false;
  }
  std::error_code ec;
  fs::remove(dir + "/photo.png", ec);         // the rectified drawing is all the session keeps
  fs::remove(dir + "/annotations.json", ec);  // marks made on an earlier photo do not fit it
  return true;
}

bool Kiosk::save_annotations(SessionUi& ui, const std::string& dir, const SessionInputs& input,
                             std::string* child_message) {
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

SessionView Kiosk::view_of(const SessionRecord* record, SessionState state) const {
  SessionView v;
  std::error_code ec;
  auto existing = [&](const std::string& path) {
    return fs::exists(path, ec) ? fs::absolute(path, ec) : fs::path();
  };
  if (record && !record->id.empty() && state != SessionState::kAttract) {
    const std::string dir = session_dir(config_.state_dir, record->id);
    v.session_id = record->id;
    v.session_dir = fs::absolute(dir, ec);
    if (state != SessionState::kCapture) v.drawing = existing(dir + "/drawing.png");
    v.annotations = existing(dir + "/annotations.json");
    v.model = existing(dir + "/build/creature.glb");
    v.preview_image = existing(dir + "/build/preview.png");
    if (config_.printer_driver == "marlin" && fs::exists(dir + "/build/filament_preview.json", ec))
      v.filament_preview = existing(dir + "/build/filament_preview.png");
    v.claim_code = record->claim_code;
    if (state == SessionState::kTicket) {
      v.ticket_qr = existing(dir + "/ticket_qr.png");
      const nlohmann::json t =
          nlohmann::json::parse(read_text(dir + "/ticket.json"), nullptr, false);
      if (t.is_object() && t.contains("ready_at") && t["ready_at"].is_number_integer())
        v.ready_time = hh_mm(t["ready_at"].get<int64_t>());
    }
  }
  if (state == SessionState::kStaff) {
    std::vector<printer::Job> all = jobs();
    std::reverse(all.begin(), all.end());  // newest first
    for (const auto& j : all) {
      std::string line =
          std::to_string(j.id) + " " + j.claim_code + " " + printer::to_string(j.state);
      if (!j.approved && j.state == JobState::kQueued) line += " (waiting for approval)";
      if (j.reprint_of) line += " (reprint of " + std::to_string(j.reprint_of) + ")";
      if (!j.message.empty()) line += " - " + j.message;
      v.staff_jobs.push_back(line);
      v.staff_job_toys.push_back(j.toy);
      fs::path preview;
      if (config_.printer_driver == "marlin" && !j.model_path.empty()) {
        const fs::path build = fs::path(j.model_path).parent_path();
        if (fs::exists(build / "filament_preview.json", ec))
          preview = existing((build / "filament_preview.png").string());
      }
      v.staff_job_previews.push_back(preview);
    }
  }
  return v;
}

bool Kiosk::check_staff_pin(const std::string& pin, std::string* message) {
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

std::string Kiosk::run_staff_command(const StaffCommand& command) {
  const std::string id = std::to_string(command.job_id);
  printer::QueueResult r;
  std::string done;
  {
    std::lock_guard lock(queue_mutex_);
    switch (command.verb) {
      case StaffCommand::Verb::kExit:
        return "";
      case StaffCommand::Verb::kReprint:
        r = queue_->reprint(command.job_id);
        done = "job " + id + " reprinted as job " + std::to_string(r.job_id);
        break;
      case StaffCommand::Verb::kApprove:
        r = queue_->approve(command.job_id);
        done = "job " + id + " approved";
        break;
      case StaffCommand::Verb::kCancel: {
        // As --staff-cancel: queued and interrupted jobs end at once; a job at the printer is
        // marked, and the printer thread cancels it there.
        r = queue_->request_cancel(command.job_id);
        const auto job = queue_->get(command.job_id);
        done = "job " + id +
               (job && job->state == JobState::kCancelled ? " cancelled" : " cancel requested");
        break;
      }
    }
  }
  const std::string message = r ? "job " + id + ": " + r.message : done;
  log_line("staff: " + message);
  return message;
}

void Kiosk::staff_screen(SessionUi& ui, SessionMachine& machine, SessionRecord* record) {
  stop_viewfinder();
  auto enter = [&](SessionState to) {
    if (record) return step(machine, *record, to);
    std::string error;
    return machine.transition(to, &error);
  };
  if (!enter(SessionState::kStaff)) return;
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
    message = run_staff_command(command);
  }
  log_line("staff mode left");
  enter(SessionState::kAttract);
}

void Kiosk::restore_session() {
  auto record = find_unfinished_session(config_.state_dir);
  if (!record) return;
  const std::string dir = session_dir(config_.state_dir, record->id);
  restore_note_ = "restored session " + record->id + " from " + to_string(record->state);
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
  const std::string camera = camera_status();
  std::lock_guard lock(status_mutex_);
  return printer_status_ + "; jobs waiting or printing: " + std::to_string(active) + "; " + camera +
         (staff_note_.empty() ? "" : "; " + staff_note_);
}

int Kiosk::purge_expired() {
  std::set<std::string> active;  // their models are still needed by the printer
  for (const auto& j : jobs())
    if (!printer::job_state_final(j.state) && j.state != JobState::kInterrupted)
      active.insert(j.session);
  return purge_expired_sessions(config_.state_dir, config_.retention_hours, now_s(), active);
}

}  // namespace cs::kiosk
