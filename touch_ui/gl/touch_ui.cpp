#include "touch_ui/gl/touch_ui.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/export/print_transform.h"
#include "pipeline/export/write_textured_obj.h"

namespace cs::touch_ui {
namespace {

using Clock = std::chrono::steady_clock;
using kiosk::SessionState;
using kiosk::UiAction;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The job id of a staff line: its first run of digits ("#12 K7Q-4M2 queued" -> 12), 0 if none.
int64_t job_id_of(const std::string& line) {
  for (size_t i = 0; i < line.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(line[i]))) {
      int64_t id = 0;
      for (; i < line.size() && std::isdigit(static_cast<unsigned char>(line[i])); ++i) {
        id = id * 10 + (line[i] - '0');
        if (id > (int64_t{1} << 50)) break;
      }
      return id;
    }
  }
  return 0;
}

// The OBJ `stem`.obj (+ `stem`_texture.png) in `dir`; untextured when the texture is missing.
std::optional<TexturedMesh> load_textured_obj(const std::filesystem::path& dir,
                                              const std::string& stem) {
  PipelineExpected<TexturedMesh> obj = read_textured_obj(dir / (stem + ".obj"));
  if (!obj) return std::nullopt;
  return std::move(*obj);
}

// The preview shows what is printed: build/creature_print.obj (+ creature_print_texture.png),
// the printable toy, turned from the printer frame into the view frame (print_to_view_frame); a
// build without it (an older CLI) shows build/creature.obj, the drawing frame, as it is.
std::optional<TexturedMesh> load_preview_model(const std::filesystem::path& model) {
  if (model.empty()) return std::nullopt;
  const std::filesystem::path dir = model.parent_path();
  if (std::optional<TexturedMesh> toy = load_textured_obj(dir, "creature_print")) {
    toy->mesh.V = print_to_view_frame(toy->mesh.V);
    return toy;
  }
  return load_textured_obj(dir, "creature");
}

// The filament panel of a build's filament preview and the filaments it uses; nothing when the
// image is missing or the panel does not fit it.
struct FilamentPreviewView {
  cv::Mat panel;
  Color background;
  std::vector<FilamentSwatch> swatches;
};
FilamentPreviewView load_filament_preview(const std::optional<kiosk::FilamentPreview>& info) {
  FilamentPreviewView out;
  if (!info || info->image.empty()) return out;
  const cv::Mat image = cv::imread(info->image.string(), cv::IMREAD_COLOR);
  if (image.empty()) return out;
  // The filament panel, less its first column (the image's divider) and a row each side, so
  // that it stays square.
  const cv::Rect panel(info->panel_px + 1, info->panel_top + 1, info->panel_px - 2,
                       info->panel_px - 2);
  if ((panel & cv::Rect(0, 0, image.cols, image.rows)) != panel) return out;
  out.panel = image(panel).clone();
  out.background = {info->background[0], info->background[1], info->background[2], 255};
  for (const auto& f : info->used)
    out.swatches.push_back({f.name, {f.srgb[0], f.srgb[1], f.srgb[2], 255}});
  return out;
}

}  // namespace

TouchUi::TouchUi(TouchUiOptions options) : options_(std::move(options)) {}

render::Expected<std::unique_ptr<TouchUi>> TouchUi::create(TouchUiOptions options) {
  std::unique_ptr<TouchUi> ui(new TouchUi(std::move(options)));
  std::promise<render::Status> started;
  std::future<render::Status> result = started.get_future();
  ui->thread_ = std::thread([raw = ui.get(), &started] { raw->render_loop(&started); });
  const render::Status up = result.get();
  if (!up) {
    ui->thread_.join();
    return Unexpected(up.error());
  }
  return ui;
}

TouchUi::~TouchUi() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

render::Expected<std::unique_ptr<kiosk::SessionUi>> make_touch_ui(TouchUiOptions options) {
  auto ui = TouchUi::create(std::move(options));
  if (!ui) return Unexpected(ui.error());
  return std::unique_ptr<kiosk::SessionUi>(std::move(*ui));
}

void TouchUi::show(SessionState state, const std::string& message) {
  std::lock_guard lock(mutex_);
  state_ = state;
  message_ = message;
  state_changed_ = true;
}

UiAction TouchUi::next_action(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  actions_cv_.wait_for(lock, timeout, [&] { return !actions_.empty() || input_ended_; });
  if (!actions_.empty()) {
    const UiAction a = actions_.front();
    actions_.pop_front();
    return a;
  }
  return input_ended_ ? UiAction::kEnd : UiAction::kNone;
}

void TouchUi::set_view(const kiosk::SessionView& view) {
  // Files are read here, on the daemon's thread, so that the render thread never waits on disk.
  cv::Mat drawing;
  if (!view.drawing.empty()) drawing = cv::imread(view.drawing.string(), cv::IMREAD_COLOR);
  std::optional<Annotations> resume;
  if (!view.annotations.empty() && std::filesystem::exists(view.annotations)) {
    AnnotationLoadResult loaded = load_annotations(view.annotations);
    if (loaded.ok()) resume = std::move(loaded.annotations);
  }
  std::optional<TexturedMesh> model = load_preview_model(view.model);
  FilamentPreviewView filament = load_filament_preview(view.filament_preview);
  std::vector<cv::Mat> staff_previews;
  for (const std::optional<kiosk::FilamentPreview>& preview : view.staff_job_previews) {
    cv::Mat small;
    if (staff_previews.size() < 32) {  // more rows than any screen has
      const FilamentPreviewView job = load_filament_preview(preview);
      if (!job.panel.empty()) cv::resize(job.panel, small, {128, 128}, 0, 0, cv::INTER_AREA);
    }
    staff_previews.push_back(small);
  }
  cv::Mat qr, thumbnail;
  if (!view.ticket_qr.empty()) qr = cv::imread(view.ticket_qr.string(), cv::IMREAD_COLOR);
  if (!view.session_dir.empty() && !view.claim_code.empty()) {
    thumbnail = cv::imread((view.session_dir / "thumbnail.png").string(), cv::IMREAD_COLOR);
  }
  std::lock_guard lock(mutex_);
  const bool drawing_changed = view.drawing != view_.drawing;
  view_ = view;
  if (drawing_changed || !drawing.empty()) {
    drawing_ = drawing;
    drawing_pending_ = true;
  }
  resume_ = std::move(resume);
  if (model) {
    preview_mesh_ = std::move(model);
    preview_pending_ = true;
  }
  qr_ = qr;
  thumbnail_ = thumbnail;
  ticket_pending_ = true;
  filament_panel_ = filament.panel;
  filament_background_ = filament.background;
  filament_swatches_pending_ = std::move(filament.swatches);
  filament_pending_ = true;
  staff_previews_ = std::move(staff_previews);
}

void TouchUi::set_preview_mesh(TexturedMesh mesh) {
  std::lock_guard lock(mutex_);
  preview_mesh_ = std::move(mesh);
  preview_pending_ = true;
}

void TouchUi::show_viewfinder(const cv::Mat& frame_bgr) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3) return;
  std::lock_guard lock(mutex_);
  frame_bgr.copyTo(viewfinder_);
  viewfinder_pending_ = true;
}

std::optional<Annotations> TouchUi::take_annotations() {
  std::lock_guard lock(mutex_);
  return annotations_taken_;
}

std::string TouchUi::take_pin() {
  std::lock_guard lock(mutex_);
  return std::exchange(pin_taken_, {});
}

kiosk::StaffCommand TouchUi::take_staff_command() {
  std::lock_guard lock(mutex_);
  if (staff_taken_.empty()) return {};
  const kiosk::StaffCommand c = staff_taken_.front();
  staff_taken_.pop_front();
  return c;
}

void TouchUi::rewind_input() {
  // The input belongs to the render thread: it rewinds it before its next poll.
  std::lock_guard lock(mutex_);
  rewind_requested_ = true;
  input_ended_ = false;
  input_error_.clear();
}

std::string TouchUi::input_error() const {
  std::lock_guard lock(mutex_);
  return input_error_;
}

bool TouchUi::wait_frames(int n, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  const int64_t target = frames_.load() + n;
  return frames_cv_.wait_for(lock, timeout, [&] { return frames_.load() >= target; });
}

cv::Mat TouchUi::last_frame() {
  std::unique_lock lock(mutex_);
  want_frame_ = true;
  const int64_t target = frames_.load() + 1;
  frames_cv_.wait_for(lock, std::chrono::seconds(10), [&] { return frames_.load() >= target; });
  want_frame_ = false;
  return frame_.clone();
}

std::vector<double> TouchUi::input_latencies_ms() {
  std::lock_guard lock(mutex_);
  return latencies_;
}

void TouchUi::push_action(UiAction a) {
  std::lock_guard lock(mutex_);
  actions_.push_back(a);
  actions_cv_.notify_all();
}

void TouchUi::handle(const InputEvent& e, double now_s) {
  last_activity_s_ = now_s;
  if (e.kind == InputEvent::kPress) {  // a scripted `press BUTTON`
    if (e.action == UiAction::kPrint && shown_ == SessionState::kPreview && !pin_pad_) {
      print_confirm_ = true;  // as a touch on Print: ask first
      return;
    }
    if (e.action == UiAction::kMakeIt && controller_) {
      std::lock_guard lock(mutex_);
      annotations_taken_ = controller_->editor().annotations();
    }
    push_action(e.action);
    return;
  }
  if (e.finger < 0 || e.finger > 9) return;
  Finger& f = fingers_[e.finger];
  const float previous_x = f.x;
  if (e.kind == InputEvent::kDown) {
    f = {true, e.x, e.y, e.x, e.y, now_s};
  } else if (e.kind == InputEvent::kMove) {
    if (!f.down) return;
    f.x = e.x;
    f.y = e.y;
  } else {
    f.down = false;
  }

  if (pin_pad_) {
    if (e.kind != InputEvent::kDown) return;
    const ui::ScreenLayout pad = ui::pin_pad_layout(config_);
    const ui::Element* hit = pad.hit(e.x, e.y);
    if (!hit) return;
    if (hit->id == "pin_ok") {
      {
        std::lock_guard lock(mutex_);
        pin_taken_ = pin_digits_;
      }
      pin_pad_ = false;
      pin_digits_.clear();
      push_action(UiAction::kStaffPin);
    } else if (hit->id == "pin_clear") {
      pin_digits_.clear();
    } else if (hit->id == "pin_close") {
      pin_pad_ = false;
      pin_digits_.clear();
    } else if (hit->id.size() == 5 && hit->id.rfind("pin_", 0) == 0 && pin_digits_.size() < 12) {
      pin_digits_ += hit->id[4];
    }
    return;
  }

  if (print_confirm_) {  // modal: only its two buttons answer
    if (e.kind != InputEvent::kDown) return;
    const ui::Element* hit = ui::print_confirm_layout(config_).hit(e.x, e.y);
    if (!hit) return;
    f.down = false;
    if (hit->id == "print_yes") {
      print_confirm_ = false;
      push_action(UiAction::kPrint);
    } else if (hit->id == "print_no") {
      print_confirm_ = false;
    }
    return;
  }

  if (shown_ == SessionState::kAnnotate && controller_) {
    ui::TouchPoint t;
    t.phase = e.kind == InputEvent::kDown   ? ui::TouchPoint::Phase::kDown
              : e.kind == InputEvent::kMove ? ui::TouchPoint::Phase::kMove
                                            : ui::TouchPoint::Phase::kUp;
    t.finger = e.finger;
    t.x = e.kind == InputEvent::kUp ? f.x : e.x;
    t.y = e.kind == InputEvent::kUp ? f.y : e.y;
    t.t_ms = static_cast<int64_t>(now_s * 1000);
    const ui::ControllerResult r = controller_->handle(t);
    if (r.action != UiAction::kNone) {
      if (r.action == UiAction::kMakeIt) {
        std::lock_guard lock(mutex_);
        annotations_taken_ = controller_->editor().annotations();
      }
      push_action(r.action);
    }
    return;
  }

  const ui::ScreenLayout layout = layout_shown();
  if (e.kind == InputEvent::kMove && shown_ == SessionState::kPreview) {
    if (const ui::Element* tt = layout.find("turntable"); tt && tt->rect.contains(f.x0, f.y0)) {
      yaw_ += (e.x - previous_x) * 0.006f;  // a swipe turns the model with the finger
    }
    return;
  }
  if (e.kind != InputEvent::kDown) return;
  // Buttons act on touch down (no double taps, no waiting for the lift).
  const ui::Element* hit = layout.hit(e.x, e.y);
  if (!hit || hit->action == UiAction::kNone) return;
  if (hit->action == UiAction::kPrint && shown_ == SessionState::kPreview) {
    f.down = false;
    print_confirm_ = true;
    return;
  }
  if (shown_ == SessionState::kStaff) {
    std::vector<std::string> jobs;
    {
      std::lock_guard lock(mutex_);
      jobs = view_.staff_jobs;
    }
    kiosk::StaffCommand command;
    if (hit->id != "staff_exit") {
      const int row = std::atoi(hit->id.c_str() + 4);               // "job_N_verb"
      if (row < 0 || row >= static_cast<int>(jobs.size())) return;  // an empty row
      command.job_id = job_id_of(jobs[static_cast<size_t>(row)]);
      command.verb = hit->id.ends_with("_cancel")    ? kiosk::StaffCommand::Verb::kCancel
                     : hit->id.ends_with("_reprint") ? kiosk::StaffCommand::Verb::kReprint
                                                     : kiosk::StaffCommand::Verb::kApprove;
    }
    {
      std::lock_guard lock(mutex_);
      staff_taken_.push_back(command);
    }
    push_action(UiAction::kStaffCommand);
    return;
  }
  if (hit->action != UiAction::kTouch) f.down = false;  // a held touch on attract may be staff's
  push_action(hit->action);
}

void TouchUi::start_annotate() {
  controller_.reset();
  screens_->set_live_mesh(TriMesh{});
  cv::Mat drawing;
  std::optional<Annotations> resume;
  std::filesystem::path dir;
  {
    std::lock_guard lock(mutex_);
    drawing = drawing_;
    resume = resume_;
    dir = view_.session_dir;
    annotations_taken_.reset();
  }
  const int w = drawing.cols > 0 ? drawing.cols : (resume ? resume->width : 0);
  const int h = drawing.rows > 0 ? drawing.rows : (resume ? resume->height : 0);
  if (w <= 0 || h <= 0) return;  // no drawing: annotate shows its buttons only
  controller_ = std::make_unique<ui::AnnotateController>(config_, drawing, w, h, resume);
  if (!dir.empty()) controller_->editor().set_autosave_dir(dir);
  live_requested_ = ~uint64_t{0};  // request the first model at once
}

FrameModel TouchUi::frame_model(double now_s) {
  FrameModel m;
  {
    std::lock_guard lock(mutex_);
    m.message = message_;
    m.claim_code = view_.claim_code;
    m.ready_time = view_.ready_time;
    m.staff_jobs = view_.staff_jobs;
    m.staff_job_toys = view_.staff_job_toys;
  }
  m.state = shown_;
  m.time_s = now_s;
  m.turntable_yaw = yaw_;
  if (shown_ == SessionState::kAnnotate && controller_) {
    m.layout = controller_->layout();
    m.annotations = controller_->live_annotations();
    m.annotate = controller_->view();
    m.can_undo = controller_->editor().can_undo();
  } else {
    m.layout = layout_shown();
  }
  if (shown_ == SessionState::kPreview) m.filament_swatches = filament_swatches_;
  if (print_confirm_) m.print_confirm = ui::print_confirm_layout(config_);
  if (pin_pad_) m.pin_pad = ui::pin_pad_layout(config_);
  m.pin_digits = pin_digits_;
  int limit = 0;
  switch (shown_) {
    case SessionState::kCapture:
    case SessionState::kAnnotate:
    case SessionState::kPreview:
      limit = options_.idle_timeout_s;
      break;
    case SessionState::kTicket:
      limit = options_.ticket_timeout_s;
      break;
    default:
      break;
  }
  if (limit > 0 && !pin_pad_) {
    const double left = limit - (now_s - last_activity_s_);
    if (left <= options_.countdown_s) {
      m.idle_seconds_left = std::max(0, static_cast<int>(std::ceil(left)));
    }
  }
  return m;
}

ui::ScreenLayout TouchUi::layout_shown() const {
  if (shown_ == SessionState::kPreview && !filament_swatches_.empty())
    return ui::preview_layout(config_, static_cast<int>(filament_swatches_.size()));
  return ui::screen_layout(shown_, config_);
}

void TouchUi::render_loop(std::promise<render::Status>* started) {
  const render::Status up = set_up();
  started->set_value(up);  // `started` is gone after this
  if (!up) return;

  const auto t0 = Clock::now();
  const double fps = options_.max_fps > 0 ? options_.max_fps : display_->refresh_hz();
  const auto interval =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / fps));
  auto next_frame = Clock::now();
  std::vector<Clock::time_point> unshown;  // when each input batch not yet on screen was read
  bool ended = false;
  while (!stop_) {
    std::vector<InputEvent> events;
    poll_input(next_frame, &ended, &events);
    const double now_s = seconds_since(t0);
    for (const InputEvent& e : events) {
      unshown.push_back(e.at == Clock::time_point{} ? Clock::now() : e.at);
    }
    take_pending_state(now_s);
    for (const InputEvent& e : events) handle(e, now_s);
    follow_staff_gesture(now_s);
    update_live_model();

    if (Clock::now() < next_frame && events.empty()) continue;
    if (!draw_frame(now_s, fps)) break;
    const auto shown_at = Clock::now();
    next_frame = std::max(next_frame + interval, shown_at);
    record_frame(shown_at, &unshown);
  }
  // GL objects go with the context, on this thread.
  controller_.reset();
  live_model_.reset();
  screens_.reset();
  display_.reset();
}

render::Status TouchUi::set_up() {
  auto display = create_display(options_.display, options_.display_options);
  if (!display) return Unexpected(display.error());
  display_ = std::move(*display);
  TouchInputOptions input_options = options_.input_options;
  input_options.screen_width = display_->width();
  input_options.screen_height = display_->height();
  auto input = create_touch_input(options_.input, input_options);
  if (!input) return Unexpected(input.error());
  config_ = options_.screen;
  config_.width_px = display_->width();
  config_.height_px = display_->height();
  auto screens = Screens::create(config_, options_.font_path);
  if (!screens) {
    return Unexpected(render::Error{screens.error().code, "touch UI: " + screens.error().message});
  }
  {
    std::lock_guard lock(mutex_);
    input_ = std::move(*input);
  }
  screens_ = std::move(*screens);
  if (options_.live_model) live_model_ = std::make_unique<ui::LiveModel>();
  return {};
}

void TouchUi::poll_input(Clock::time_point next_frame, bool* ended,
                         std::vector<InputEvent>* events) {
  {
    std::lock_guard lock(mutex_);
    if (rewind_requested_) {
      rewind_requested_ = false;
      input_->rewind();
      *ended = false;
    }
  }
  const auto wait = std::max(Clock::duration::zero(), next_frame - Clock::now());
  if (*ended) {
    std::this_thread::sleep_for(wait);
    return;
  }
  const bool alive =
      input_->poll(*events, std::chrono::duration_cast<std::chrono::milliseconds>(wait));
  if (!alive) {
    *ended = true;
    std::lock_guard lock(mutex_);
    input_ended_ = true;
    input_error_ = input_->error();
    actions_cv_.notify_all();
  }
}

void TouchUi::take_pending_state(double now_s) {
  std::unique_lock lock(mutex_);
  if (state_changed_) {
    state_changed_ = false;
    const SessionState previous = shown_;
    shown_ = state_;
    last_activity_s_ = now_s;
    pin_pad_ = false;
    pin_digits_.clear();
    print_confirm_ = false;
    input_->state_shown(shown_);
    if (shown_ == SessionState::kAnnotate && previous != SessionState::kAnnotate) {
      lock.unlock();
      start_annotate();
      lock.lock();
    }
  }
  if (drawing_pending_) {
    screens_->set_drawing(drawing_);
    drawing_pending_ = false;
  }
  if (viewfinder_pending_) {
    screens_->set_viewfinder(viewfinder_);
    viewfinder_pending_ = false;
  }
  if (preview_pending_ && preview_mesh_) {
    (void)screens_->set_preview_mesh(*preview_mesh_);
    preview_pending_ = false;
  }
  if (ticket_pending_) {
    screens_->set_ticket_images(qr_, thumbnail_);
    ticket_pending_ = false;
  }
  if (filament_pending_) {
    screens_->set_filament_preview(filament_panel_, filament_background_);
    filament_swatches_ = screens_->has_filament_preview() ? filament_swatches_pending_
                                                          : std::vector<FilamentSwatch>{};
    screens_->set_staff_previews(staff_previews_);
    filament_pending_ = false;
  }
}

void TouchUi::follow_staff_gesture(double now_s) {
  const ui::ScreenLayout layout = layout_shown();
  const ui::Element* staff_corner = layout.find("staff");
  // The staff gesture: a finger held still in the top-right corner.
  if (pin_pad_ || !staff_corner || shown_ == SessionState::kStaff) return;
  for (Finger& f : fingers_) {
    if (f.down && staff_corner->rect.contains(f.x0, f.y0) &&
        staff_corner->rect.contains(f.x, f.y) && now_s - f.since_s >= options_.staff_hold_s) {
      pin_pad_ = true;
      pin_digits_.clear();
      print_confirm_ = false;
      f.down = false;
    }
  }
}

void TouchUi::update_live_model() {
  // The live 3D view: model the selected part whenever the live annotations change.
  if (!controller_ || !live_model_ || shown_ != SessionState::kAnnotate) return;
  if (controller_->live_revision() != live_requested_) {
    live_requested_ = controller_->live_revision();
    const int part = controller_->editor().selected();
    if (part >= 0) live_model_->request(controller_->live_annotations(), part);
  }
  if (auto result = live_model_->take_result(); result && result->ok) {
    screens_->set_live_mesh(result->mesh);
  }
}

bool TouchUi::draw_frame(double now_s, double fps) {
  // Idle spin of the turntable, with the swipe's momentum gone.
  bool finger_down = false;
  for (const Finger& f : fingers_) finger_down = finger_down || f.down;
  if (!finger_down) yaw_ += static_cast<float>(0.35 / fps);

  const FrameModel model = frame_model(now_s);
  if (render::Status s = display_->begin_frame(); !s) {
    std::lock_guard lock(mutex_);
    input_ended_ = true;
    input_error_ = "display: " + s.error().message;
    actions_cv_.notify_all();
    return false;
  }
  screens_->draw(model, display_->width(), display_->height(), display_->flip_y());
  (void)display_->end_frame();
  return true;
}

void TouchUi::record_frame(Clock::time_point shown_at, std::vector<Clock::time_point>* unshown) {
  {
    std::lock_guard lock(mutex_);
    if (!unshown->empty()) {  // one figure per frame: its oldest event
      const auto oldest = *std::min_element(unshown->begin(), unshown->end());
      latencies_.push_back(std::chrono::duration<double, std::milli>(shown_at - oldest).count());
    }
    unshown->clear();
    if (want_frame_) {
      auto frame = display_->read_frame();
      frame_ = frame ? *frame : cv::Mat();
    }
    ++frames_;
  }
  frames_cv_.notify_all();
}

}  // namespace cs::touch_ui
