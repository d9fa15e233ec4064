// Touch scripts (docs/session.md, "Touch scripts"): timestamped touch events and screen
// actions, replayed through a SessionUi so that a whole session runs without a screen.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "session/session_ui.h"

namespace cs::kiosk {

struct TouchEvent {
  // `pin` and `staff` lines are presses of kStaffPin / kStaffCommand with a payload.
  enum Kind { kDown, kMove, kUp, kTap, kPress, kWait, kExpect };
  int64_t t_ms = 0;  // from the start of the script
  Kind kind = kTap;
  int finger = 0, x = 0, y = 0;                 // down/move/up/tap
  UiAction action = UiAction::kNone;            // press
  SessionState state = SessionState::kAttract;  // wait/expect
  std::string pin;                              // press kStaffPin: the digits typed
  StaffCommand staff;                           // press kStaffCommand: the command
  int line = 0;
};

// Parses a script; the first malformed line is an error (kBadScript) "FILE:LINE: what".
SessionExpected<std::vector<TouchEvent>> parse_touch_script(const std::string& text,
                                                            const std::string& file);

// What ScriptedUi does with the fingers on the annotate screen, when it has one: in
// --simulate the touch UI's annotate controller (annotate_input.h), so that a script's strokes
// become annotations exactly as on the kiosk's screen.
class AnnotateInput {
 public:
  enum class Phase { kDown, kMove, kUp };
  virtual ~AnnotateInput() = default;
  // The annotate screen is shown with `view` (its drawing, the annotations to resume from).
  virtual void begin(const SessionView& view) = 0;
  // One finger event on it (screen px); the button it pressed (retake, make_it, cancel), or
  // kNone.
  virtual UiAction touch(Phase phase, int finger, int x, int y, int64_t t_ms) = 0;
  // The annotations made since begin(); nullopt when the fingers changed nothing.
  virtual std::optional<Annotations> annotations() = 0;
};

// Replays a script as the UI. Each session replays the script from its start (rewind());
// times are honoured in real time. `wait STATE` waits up to `wait_timeout` for the daemon to
// show STATE; `expect STATE` fails unless it shows STATE now. A failure ends the replay with
// kEnd and error() = "FILE:LINE: what".
class ScriptedUi final : public SessionUi {
 public:
  struct Options {
    int screen_width = 1920, screen_height = 1080;
    std::chrono::milliseconds wait_timeout{90000};
    int tap_slop_px = 24;  // a down/up pair further apart than this is a swipe, not a tap
  };
  ScriptedUi(std::vector<TouchEvent> events, std::string file, Options options);
  // From now on the fingers on the annotate screen go to `input` (buttons included).
  void set_annotate_input(std::unique_ptr<AnnotateInput> input) { annotate_ = std::move(input); }

  void rewind();
  void show(SessionState state, const std::string& message) override;
  UiAction next_action(std::chrono::milliseconds timeout) override;
  void set_view(const SessionView& view) override { view_ = view; }
  void show_viewfinder(const cv::Mat& frame_bgr) override;
  std::optional<Annotations> take_annotations() override;
  std::string take_pin() override;
  StaffCommand take_staff_command() override;

  bool finished() const { return next_ >= events_.size(); }
  const std::string& error() const { return error_; }
  // Every state shown since the last rewind, in order ("attract capture annotate ...").
  const std::vector<SessionState>& shown() const { return shown_; }
  const std::string& last_message() const { return last_message_; }
  // Every non-empty message shown since the last rewind, in order.
  const std::vector<std::string>& messages() const { return messages_; }
  // Viewfinder frames received since the last rewind (from the camera's thread).
  int viewfinder_frames() const { return viewfinder_frames_.load(); }

 private:
  UiAction fail(const TouchEvent& event, const std::string& what);
  // A finger event on the annotate screen through annotate_; kNone if it pressed nothing.
  UiAction annotate_touch(const TouchEvent& event);

  std::vector<TouchEvent> events_;
  std::string file_;
  Options options_;
  std::size_t next_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::optional<std::chrono::steady_clock::time_point> wait_since_;
  SessionState state_ = SessionState::kAttract;
  std::vector<SessionState> shown_;
  std::string last_message_, error_;
  std::vector<std::string> messages_;
  std::atomic<int> viewfinder_frames_{0};
  std::string pin_;
  StaffCommand staff_command_;
  SessionView view_;
  std::unique_ptr<AnnotateInput> annotate_;
  struct Finger {
    bool down = false;
    int x0 = 0, y0 = 0;  // where it touched
    int x = 0, y = 0;    // where it is now
  };
  Finger fingers_[10];
};

}  // namespace cs::kiosk
