// Touch input for the touch UI, behind one interface with backends registered by name:
//   "script"    replays a cs::kiosk touch script (session/touch_script.h,
//               docs/session.md) in real time: down/move/up/tap become touches, press a
//               button press, wait/expect are checked against the state the UI shows.
//   "libinput"  libinput on udev seat "seat0": touch down/motion/up, transformed to the
//               screen size. Fails with a message when there is no seat or no permission.
//   "window"    the "window" display's mouse (display_x11.cpp): button 1 press/motion/release
//               are finger 0; closing the window ends the input. Needs that display open.
// Coordinates are screen pixels, origin top left. poll() is called from one thread (the UI's
// render thread).
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "render/expected.h"
#include "session/session_ui.h"
#include "session/touch_script.h"

namespace cs::touch_ui {

struct InputEvent {
  enum Kind { kDown, kMove, kUp, kPress };
  Kind kind = kDown;
  int finger = 0;
  float x = 0, y = 0;
  kiosk::UiAction action = kiosk::UiAction::kNone;  // kPress
  // When it happened: a script event's due time, a device event's arrival (for latency).
  std::chrono::steady_clock::time_point at{};
};

class TouchInput {
 public:
  virtual ~TouchInput() = default;
  virtual std::string_view name() const = 0;
  // Waits at most `timeout` for events and appends them. False when the input is gone (a script
  // that ended or failed, a device that vanished): the UI reports kEnd.
  virtual bool poll(std::vector<InputEvent>& out, std::chrono::milliseconds timeout) = 0;
  // The UI shows `state` now (scripts' wait/expect).
  virtual void state_shown(kiosk::SessionState state) { (void)state; }
  // Restarts a script from its first line (each session replays it); no-op elsewhere.
  virtual void rewind() {}
  // Why the input ended ("FILE:LINE: what" for a script), or "".
  virtual std::string error() const { return {}; }
};

struct TouchInputOptions {
  int screen_width = 1920, screen_height = 1080;
  // script: the events (parse_touch_script) and the file name for messages.
  std::vector<kiosk::TouchEvent> script;
  std::string script_name = "script";
  std::chrono::milliseconds wait_timeout{180000};  // twice timeouts.idle_s
  std::string seat = "seat0";                      // libinput
};

using TouchInputFactory =
    std::function<render::Expected<std::unique_ptr<TouchInput>>(const TouchInputOptions&)>;
// Adds a backend; false for an empty name or factory, or a name already there (the first stays).
bool register_touch_input(const std::string& name, TouchInputFactory factory);
std::vector<std::string> touch_inputs();
render::Expected<std::unique_ptr<TouchInput>> create_touch_input(const std::string& name,
                                                                 const TouchInputOptions& options);
// The built-in "window" factory (display_x11.cpp).
render::Expected<std::unique_ptr<TouchInput>> create_window_input(const TouchInputOptions& options);

}  // namespace cs::touch_ui
