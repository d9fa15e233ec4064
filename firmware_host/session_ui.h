// What the kiosk daemon drives on the screen and reads back from it (docs/session.md). The
// touch UI (touch_ui/, issue #5) implements SessionUi; until it exists, a replayed touch
// script (touch_script.h) does, for --simulate and the tests. The daemon owns the state
// machine: a UI only shows states and reports the child's actions on the current screen.
#pragma once

#include <chrono>
#include <string>

#include "firmware_host/session_state.h"

namespace cs::kiosk {

// The buttons of the screens (their places: screen_button_at). kTouch is a touch anywhere
// on the attract screen.
enum class UiAction {
  kNone,  // nothing happened within the timeout (idle)
  kEnd,   // the input is gone (script finished or failed, UI closed): end the session
  kTouch,
  kShutter,  // capture: take the still
  kRetake,   // annotate: back to capture
  kMakeIt,   // annotate: annotations are done, build
  kChange,   // preview: back to annotate
  kPrint,    // preview
  kDone,     // ticket
  kCancel,   // capture, annotate: back to attract
};
const char* to_string(UiAction action);
UiAction parse_ui_action(const std::string& name);  // "make_it" -> kMakeIt; kNone if unknown

class SessionUi {
 public:
  virtual ~SessionUi() = default;
  // The daemon entered `state`; `message` is one line for the child (may be empty).
  virtual void show(SessionState state, const std::string& message) = 0;
  // Waits at most `timeout` for the child's next action on the screen last shown.
  virtual UiAction next_action(std::chrono::milliseconds timeout) = 0;
};

// The button under screen point (x, y) on `state`'s screen of a `width` x `height` display;
// kNone where there is none. The layout is the one docs/session.md documents.
UiAction screen_button_at(SessionState state, int x, int y, int width, int height);

}  // namespace cs::kiosk
