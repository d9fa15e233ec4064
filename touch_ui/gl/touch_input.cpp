#include "touch_ui/gl/touch_input.h"

#include "touch_ui/gl/internal/backend_registry.h"

#include <fcntl.h>
#include <libinput.h>
#include <libudev.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <thread>

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

namespace {

using Clock = std::chrono::steady_clock;
using kiosk::SessionState;
using kiosk::TouchEvent;

class ScriptInput final : public TouchInput {
 public:
  explicit ScriptInput(const TouchInputOptions& options)
      : events_(options.script), file_(options.script_name), wait_timeout_(options.wait_timeout) {
    rewind();
  }
  std::string_view name() const override { return "script"; }
  void rewind() override {
    next_ = 0;
    start_ = Clock::now();
    wait_since_.reset();
    error_.clear();
  }
  void state_shown(SessionState state) override { state_.store(state); }
  std::string error() const override { return error_; }

  bool poll(std::vector<InputEvent>& out, std::chrono::milliseconds timeout) override {
    const auto give_up = Clock::now() + timeout;
    while (next_ < events_.size()) {
      const TouchEvent& e = events_[next_];
      const auto due = start_ + std::chrono::milliseconds(e.t_ms);
      if (due > Clock::now()) {
        if (!out.empty()) return true;  // deliver what fell due before waiting on
        if (due > give_up) {
          std::this_thread::sleep_until(give_up);
          return true;
        }
        std::this_thread::sleep_until(due);
      }
      const size_t first_new = out.size();
      switch (e.kind) {
        case TouchEvent::kWait:
          if (state_.load() == e.state) {
            wait_since_.reset();
            ++next_;
            continue;
          }
          if (!wait_since_) wait_since_ = Clock::now();
          if (Clock::now() - *wait_since_ >= wait_timeout_) {
            return fail(e, std::string("timed out waiting for `") + kiosk::to_string(e.state) +
                               "` (the kiosk shows `" + kiosk::to_string(state_.load()) + "`)");
          }
          if (!out.empty() || Clock::now() >= give_up) return true;
          std::this_thread::sleep_until(
              std::min(give_up, Clock::now() + std::chrono::milliseconds(5)));
          continue;
        case TouchEvent::kExpect:
          if (state_.load() != e.state) {
            return fail(e, std::string("expected `") + kiosk::to_string(e.state) +
                               "`, the kiosk shows `" + kiosk::to_string(state_.load()) + "`");
          }
          ++next_;
          continue;
        case TouchEvent::kPress:
          out.push_back({InputEvent::kPress, 0, 0, 0, e.action});
          break;
        case TouchEvent::kDown:
          out.push_back({InputEvent::kDown, e.finger, float(e.x), float(e.y)});
          break;
        case TouchEvent::kMove:
          out.push_back({InputEvent::kMove, e.finger, float(e.x), float(e.y)});
          break;
        case TouchEvent::kUp:
          out.push_back({InputEvent::kUp, e.finger, 0, 0});
          break;
        case TouchEvent::kTap:
          out.push_back({InputEvent::kDown, 9, float(e.x), float(e.y)});
          out.push_back({InputEvent::kUp, 9, float(e.x), float(e.y)});
          break;
      }
      for (size_t k = first_new; k < out.size(); ++k) out[k].at = due;
      ++next_;
      // A press or a wait depends on the screen that the events so far lead to: hand them over.
      if (next_ < events_.size() &&
          (events_[next_].kind == TouchEvent::kWait || events_[next_].kind == TouchEvent::kExpect ||
           events_[next_].kind == TouchEvent::kPress)) {
        return true;
      }
    }
    return !out.empty();
  }

 private:
  bool fail(const TouchEvent& e, const std::string& what) {
    error_ = file_ + ":" + std::to_string(e.line) + ": " + what;
    next_ = events_.size();
    return false;
  }
  std::vector<TouchEvent> events_;
  std::string file_;
  std::chrono::milliseconds wait_timeout_;
  size_t next_ = 0;
  Clock::time_point start_;
  std::optional<Clock::time_point> wait_since_;
  std::atomic<SessionState> state_{SessionState::kAttract};
  std::string error_;
};

// libinput over udev: touch screens on the seat.
class LibinputInput final : public TouchInput {
 public:
  static render::Expected<std::unique_ptr<TouchInput>> create(const TouchInputOptions& options) {
    std::unique_ptr<LibinputInput> in(new LibinputInput);
    in->width_ = options.screen_width;
    in->height_ = options.screen_height;
    in->udev_ = udev_new();
    if (!in->udev_)
      return Unexpected(Error{RenderErrc::kNoDevice, "libinput input: udev_new failed"});
    static const libinput_interface kInterface = {[](const char* path, int flags, void*) -> int {
                                                    const int fd = ::open(path, flags | O_CLOEXEC);
                                                    return fd < 0 ? -errno : fd;
                                                  },
                                                  [](int fd, void*) { ::close(fd); }};
    in->li_ = libinput_udev_create_context(&kInterface, nullptr, in->udev_);
    if (!in->li_)
      return Unexpected(
          Error{RenderErrc::kNoDevice, "libinput input: libinput_udev_create_context failed"});
    if (libinput_udev_assign_seat(in->li_, options.seat.c_str()) != 0) {
      return Unexpected(Error{RenderErrc::kNoDevice,
                              "libinput input: cannot assign udev seat '" + options.seat +
                                  "' (no seat, or no permission for /dev/input: run as a member "
                                  "of group input)"});
    }
    // Device-added events arrive on the first dispatch: count the touch screens.
    libinput_dispatch(in->li_);
    std::vector<InputEvent> ignored;
    in->drain(ignored);
    if (in->touch_devices_ == 0) {
      return Unexpected(
          Error{RenderErrc::kNoDevice, "libinput input: seat '" + options.seat +
                                           "' has no touch device (or no permission to open one)"});
    }
    return std::unique_ptr<TouchInput>(std::move(in));
  }
  ~LibinputInput() override {
    if (li_) libinput_unref(li_);
    if (udev_) udev_unref(udev_);
  }
  std::string_view name() const override { return "libinput"; }
  bool poll(std::vector<InputEvent>& out, std::chrono::milliseconds timeout) override {
    pollfd p{libinput_get_fd(li_), POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r < 0 && errno != EINTR) return false;
    libinput_dispatch(li_);
    drain(out);
    return touch_devices_ > 0;
  }

 private:
  LibinputInput() = default;
  void drain(std::vector<InputEvent>& out) {
    while (libinput_event* ev = libinput_get_event(li_)) {
      const libinput_event_type type = libinput_event_get_type(ev);
      libinput_device* device = libinput_event_get_device(ev);
      if (type == LIBINPUT_EVENT_DEVICE_ADDED &&
          libinput_device_has_capability(device, LIBINPUT_DEVICE_CAP_TOUCH)) {
        ++touch_devices_;
      } else if (type == LIBINPUT_EVENT_DEVICE_REMOVED &&
                 libinput_device_has_capability(device, LIBINPUT_DEVICE_CAP_TOUCH)) {
        --touch_devices_;
      } else if (type == LIBINPUT_EVENT_TOUCH_DOWN || type == LIBINPUT_EVENT_TOUCH_MOTION ||
                 type == LIBINPUT_EVENT_TOUCH_UP) {
        libinput_event_touch* t = libinput_event_get_touch_event(ev);
        const int slot = std::clamp(libinput_event_touch_get_seat_slot(t), 0, 9);
        InputEvent e;
        e.finger = slot;
        if (type == LIBINPUT_EVENT_TOUCH_UP) {
          e.kind = InputEvent::kUp;
        } else {
          e.kind = type == LIBINPUT_EVENT_TOUCH_DOWN ? InputEvent::kDown : InputEvent::kMove;
          e.x = static_cast<float>(
              libinput_event_touch_get_x_transformed(t, static_cast<uint32_t>(width_)));
          e.y = static_cast<float>(
              libinput_event_touch_get_y_transformed(t, static_cast<uint32_t>(height_)));
        }
        e.at = Clock::now();
        out.push_back(e);
      }
      libinput_event_destroy(ev);
    }
  }
  udev* udev_ = nullptr;
  libinput* li_ = nullptr;
  int width_ = 0, height_ = 0;
  int touch_devices_ = 0;
};

BackendRegistry<TouchInputFactory>& registry() {
  static BackendRegistry<TouchInputFactory> r(
      {{"script",
        [](const TouchInputOptions& o) -> render::Expected<std::unique_ptr<TouchInput>> {
          return std::unique_ptr<TouchInput>(std::make_unique<ScriptInput>(o));
        }},
       {"libinput", LibinputInput::create},
       {"window", create_window_input}});
  return r;
}

}  // namespace

bool register_touch_input(const std::string& name, TouchInputFactory factory) {
  return registry().add(name, std::move(factory));
}

std::vector<std::string> touch_inputs() { return registry().names(); }

render::Expected<std::unique_ptr<TouchInput>> create_touch_input(const std::string& name,
                                                                 const TouchInputOptions& options) {
  std::string known;
  const TouchInputFactory factory = registry().find(name, known);
  if (!factory) {
    return Unexpected(Error{RenderErrc::kUnknownBackend,
                            "unknown touch input '" + name + "' (known: " + known + ")"});
  }
  return factory(options);
}

}  // namespace cs::touch_ui
