#include "session/touch_script.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <thread>
#include <utility>

namespace cs::kiosk {

namespace {
bool parse_int(const std::string& s, int64_t lo, int64_t hi, int64_t* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}
}  // namespace

SessionExpected<std::vector<TouchEvent>> parse_touch_script(const std::string& text,
                                                            const std::string& file) {
  std::vector<TouchEvent> events;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  int64_t last_t = 0;
  auto bad = [&](const std::string& what) -> SessionExpected<std::vector<TouchEvent>> {
    return cs::Unexpected(
        SessionError{SessionErrc::kBadScript, file + ":" + std::to_string(number) + ": " + what});
  };
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty()) continue;
    if (w.size() < 2) return bad("expected `T_MS EVENT ARGS`");
    TouchEvent e;
    e.line = number;
    if (!parse_int(w[0], 0, int64_t{24} * 3600 * 1000, &e.t_ms))
      return bad("time `" + w[0] + "` is not a number of milliseconds");
    if (e.t_ms < last_t) return bad("time goes backwards");
    last_t = e.t_ms;
    const std::string& kind = w[1];
    const std::size_t args = w.size() - 2;
    int64_t v[3] = {0, 0, 0};
    // `with_finger`: the first number is a finger id 0-9, the rest are pixel coordinates.
    auto ints = [&](std::size_t n, bool with_finger) -> bool {
      if (args != n) return false;
      for (std::size_t i = 0; i < n; ++i) {
        const bool finger = with_finger && i == 0;
        if (!parse_int(w[2 + i], finger ? 0 : -100000, finger ? 9 : 100000, &v[i])) return false;
      }
      return true;
    };
    if (kind == "down" || kind == "move") {
      if (!ints(3, true)) return bad(kind + " needs `ID X Y` (finger 0-9, pixels)");
      e.kind = kind == "down" ? TouchEvent::kDown : TouchEvent::kMove;
      e.finger = static_cast<int>(v[0]);
      e.x = static_cast<int>(v[1]);
      e.y = static_cast<int>(v[2]);
    } else if (kind == "up") {
      if (!ints(1, true)) return bad("up needs `ID` (finger 0-9)");
      e.kind = TouchEvent::kUp;
      e.finger = static_cast<int>(v[0]);
    } else if (kind == "tap") {
      if (!ints(2, false)) return bad("tap needs `X Y` (pixels)");
      e.kind = TouchEvent::kTap;
      e.x = static_cast<int>(v[0]);
      e.y = static_cast<int>(v[1]);
    } else if (kind == "press") {
      if (args != 1) return bad("press needs one button name");
      e.kind = TouchEvent::kPress;
      e.action = parse_ui_action(w[2]);
      if (e.action == UiAction::kNone) return bad("unknown button `" + w[2] + "`");
    } else if (kind == "wait" || kind == "expect") {
      if (args != 1) return bad(kind + " needs one state name");
      const auto state = parse_session_state(w[2]);
      if (!state) return bad("unknown state `" + w[2] + "`");
      e.kind = kind == "wait" ? TouchEvent::kWait : TouchEvent::kExpect;
      e.state = *state;
    } else if (kind == "pin") {
      // The staff gesture, the digits typed on the PIN pad and its OK, as one event.
      if (args != 1 || w[2].size() > 16 ||
          w[2].find_first_not_of("0123456789") != std::string::npos)
        return bad("pin needs the digits typed (0-9, at most 16)");
      e.kind = TouchEvent::kPress;
      e.action = UiAction::kStaffPin;
      e.pin = w[2];
    } else if (kind == "staff") {
      using Verb = StaffCommand::Verb;
      e.kind = TouchEvent::kPress;
      e.action = UiAction::kStaffCommand;
      const std::string verb = args >= 1 ? w[2] : "";
      if (verb == "exit" && args == 1) {
        e.staff.verb = Verb::kExit;
      } else if ((verb == "cancel" || verb == "reprint" || verb == "approve") && args == 2 &&
                 parse_int(w[3], 1, int64_t{1} << 53, &e.staff.job_id)) {
        e.staff.verb = verb == "cancel"    ? Verb::kCancel
                       : verb == "reprint" ? Verb::kReprint
                                           : Verb::kApprove;
      } else {
        return bad("staff needs `exit`, or `cancel`, `reprint` or `approve` and a job id");
      }
    } else {
      return bad("unknown event `" + kind + "`");
    }
    events.push_back(e);
  }
  return events;
}

ScriptedUi::ScriptedUi(std::vector<TouchEvent> events, std::string file, Options options)
    : events_(std::move(events)), file_(std::move(file)), options_(options) {
  rewind();
}

void ScriptedUi::rewind() {
  next_ = 0;
  start_ = std::chrono::steady_clock::now();
  wait_since_.reset();
  shown_.clear();
  messages_.clear();
  viewfinder_frames_ = 0;
  error_.clear();
  for (auto& f : fingers_) f = {};
}

void ScriptedUi::show(SessionState state, const std::string& message) {
  if (annotate_ && state == SessionState::kAnnotate && state_ != SessionState::kAnnotate)
    annotate_->begin(view_);
  state_ = state;
  shown_.push_back(state);
  if (!message.empty()) {
    last_message_ = message;
    messages_.push_back(message);
  }
}

void ScriptedUi::show_viewfinder(const cv::Mat& frame_bgr) {
  if (!frame_bgr.empty()) ++viewfinder_frames_;
}

std::optional<Annotations> ScriptedUi::take_annotations() {
  if (!annotate_) return std::nullopt;
  return annotate_->annotations();
}

UiAction ScriptedUi::annotate_touch(const TouchEvent& e) {
  using Phase = AnnotateInput::Phase;
  switch (e.kind) {
    case TouchEvent::kDown:
      return annotate_->touch(Phase::kDown, e.finger, e.x, e.y, e.t_ms);
    case TouchEvent::kMove:
      return annotate_->touch(Phase::kMove, e.finger, e.x, e.y, e.t_ms);
    case TouchEvent::kUp:
      return annotate_->touch(Phase::kUp, e.finger, fingers_[e.finger].x, fingers_[e.finger].y,
                              e.t_ms);
    case TouchEvent::kTap: {  // finger 9, down and up at the point (buttons act on the down)
      const UiAction a = annotate_->touch(Phase::kDown, 9, e.x, e.y, e.t_ms);
      const UiAction b = annotate_->touch(Phase::kUp, 9, e.x, e.y, e.t_ms);
      return a != UiAction::kNone ? a : b;
    }
    default:
      return UiAction::kNone;
  }
}

std::string ScriptedUi::take_pin() { return std::exchange(pin_, std::string()); }

StaffCommand ScriptedUi::take_staff_command() {
  return std::exchange(staff_command_, StaffCommand{});
}

UiAction ScriptedUi::fail(const TouchEvent& event, const std::string& what) {
  error_ = file_ + ":" + std::to_string(event.line) + ": " + what;
  next_ = events_.size();
  return UiAction::kEnd;
}

UiAction ScriptedUi::next_action(std::chrono::milliseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto give_up = Clock::now() + timeout;
  while (next_ < events_.size()) {
    const TouchEvent& e = events_[next_];
    const auto due = start_ + std::chrono::milliseconds(e.t_ms);
    if (due > give_up) {
      std::this_thread::sleep_until(give_up);
      return UiAction::kNone;  // the child did nothing for `timeout`
    }
    std::this_thread::sleep_until(due);
    const bool finger_event = e.kind == TouchEvent::kDown || e.kind == TouchEvent::kMove ||
                              e.kind == TouchEvent::kUp || e.kind == TouchEvent::kTap;
    if (annotate_ && state_ == SessionState::kAnnotate && finger_event) {
      const UiAction a = annotate_touch(e);
      if (e.kind == TouchEvent::kDown) fingers_[e.finger] = {true, e.x, e.y, e.x, e.y};
      if (e.kind == TouchEvent::kMove && fingers_[e.finger].down)
        fingers_[e.finger].x = e.x, fingers_[e.finger].y = e.y;
      if (e.kind == TouchEvent::kUp) fingers_[e.finger].down = false;
      ++next_;
      if (a != UiAction::kNone) return a;
      continue;
    }
    switch (e.kind) {
      case TouchEvent::kWait:
        if (state_ == e.state) {
          wait_since_.reset();
          ++next_;
          continue;
        }
        if (!wait_since_) wait_since_ = Clock::now();
        if (Clock::now() - *wait_since_ >= options_.wait_timeout)
          return fail(e, std::string("timed out waiting for `") + to_string(e.state) +
                             "` (the kiosk shows `" + to_string(state_) + "`)");
        std::this_thread::sleep_until(
            std::min(give_up, Clock::now() + std::chrono::milliseconds(20)));
        if (Clock::now() >= give_up) return UiAction::kNone;
        continue;
      case TouchEvent::kExpect:
        if (state_ != e.state)
          return fail(e, std::string("expected `") + to_string(e.state) + "`, the kiosk shows `" +
                             to_string(state_) + "`");
        ++next_;
        continue;
      case TouchEvent::kPress:
        ++next_;
        if (e.action == UiAction::kStaffPin) pin_ = e.pin;
        if (e.action == UiAction::kStaffCommand) staff_command_ = e.staff;
        return e.action;
      case TouchEvent::kDown:
        fingers_[e.finger] = {true, e.x, e.y, e.x, e.y};
        ++next_;
        continue;
      case TouchEvent::kMove:
        if (fingers_[e.finger].down) fingers_[e.finger].x = e.x, fingers_[e.finger].y = e.y;
        ++next_;
        continue;
      case TouchEvent::kUp:
      case TouchEvent::kTap: {
        int x = e.x, y = e.y;
        bool tap = true;
        if (e.kind == TouchEvent::kUp) {
          Finger& f = fingers_[e.finger];
          // An up without a down is ignored (a controller glitch); a finger that moved
          // further than the slop was a swipe, not a press.
          tap = f.down && std::abs(f.x - f.x0) <= options_.tap_slop_px &&
                std::abs(f.y - f.y0) <= options_.tap_slop_px;
          x = f.x0;
          y = f.y0;
          f.down = false;
        }
        ++next_;
        if (!tap) continue;
        const UiAction a =
            screen_button_at(state_, x, y, options_.screen_width, options_.screen_height);
        if (a != UiAction::kNone) return a;
        continue;  // a touch where no button is
      }
    }
  }
  return UiAction::kEnd;
}

}  // namespace cs::kiosk
