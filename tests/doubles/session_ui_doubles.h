// SessionUi test doubles, layered: a null UI that shows nothing and has no child, a recording
// UI that keeps every screen shown with the view in force (and may forward to a real UI), and
// a scripted UI whose child presses a queue of buttons.
#pragma once

#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "session/session_ui.h"

namespace cs::testing {

// Nobody at the screen: every wait ends the session.
class NullSessionUi : public kiosk::SessionUi {
 public:
  void show(kiosk::SessionState, const std::string&) override {}
  kiosk::UiAction next_action(std::chrono::milliseconds) override { return kiosk::UiAction::kEnd; }
};

// Records what the daemon shows; with `forward_to`, the real UI shows it and answers.
class RecordingSessionUi : public NullSessionUi {
 public:
  RecordingSessionUi() = default;
  explicit RecordingSessionUi(kiosk::SessionUi& forward_to) : forward_(&forward_to) {}

  void show(kiosk::SessionState state, const std::string& message) override {
    {
      std::lock_guard lock(mutex_);
      shown_.emplace_back(state, message);
      views_.push_back(view_);
    }
    if (forward_) forward_->show(state, message);
  }
  kiosk::UiAction next_action(std::chrono::milliseconds timeout) override {
    return forward_ ? forward_->next_action(timeout) : NullSessionUi::next_action(timeout);
  }
  void set_view(const kiosk::SessionView& view) override {
    {
      std::lock_guard lock(mutex_);
      view_ = view;
      ++views_set_;
    }
    if (forward_) forward_->set_view(view);
  }
  void show_viewfinder(const cv::Mat& frame) override {
    if (forward_) forward_->show_viewfinder(frame);
  }
  std::optional<Annotations> take_annotations() override {
    return forward_ ? forward_->take_annotations() : std::nullopt;
  }
  std::string take_pin() override { return forward_ ? forward_->take_pin() : ""; }
  kiosk::StaffCommand take_staff_command() override {
    return forward_ ? forward_->take_staff_command() : kiosk::StaffCommand{};
  }

  // Every show(): the state and its message, and the view set before it.
  std::vector<std::pair<kiosk::SessionState, std::string>> shown() const {
    std::lock_guard lock(mutex_);
    return shown_;
  }
  std::vector<kiosk::SessionView> views() const {
    std::lock_guard lock(mutex_);
    return views_;
  }
  int views_set() const {
    std::lock_guard lock(mutex_);
    return views_set_;
  }

 private:
  kiosk::SessionUi* forward_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<std::pair<kiosk::SessionState, std::string>> shown_;
  std::vector<kiosk::SessionView> views_;
  kiosk::SessionView view_;
  int views_set_ = 0;
};

// A child who presses `actions` in order (then leaves), types `pin` on the staff pad, makes
// `annotations` on the annotate screen (nullopt: none, the daemon uses its fallback file) and
// gives `commands` on the staff screen.
class ScriptedSessionUi : public RecordingSessionUi {
 public:
  std::deque<kiosk::UiAction> actions;
  std::optional<Annotations> annotations;
  std::string pin;
  std::deque<kiosk::StaffCommand> commands;

  kiosk::UiAction next_action(std::chrono::milliseconds) override {
    if (actions.empty()) return kiosk::UiAction::kEnd;
    const kiosk::UiAction a = actions.front();
    actions.pop_front();
    return a;
  }
  std::optional<Annotations> take_annotations() override { return annotations; }
  std::string take_pin() override { return pin; }
  kiosk::StaffCommand take_staff_command() override {
    if (commands.empty()) return {};
    kiosk::StaffCommand c = commands.front();
    commands.pop_front();
    return c;
  }
};

}  // namespace cs::testing
