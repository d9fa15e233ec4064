// The kiosk session state machine (docs/session.md has the graph). Every screen of the touch
// UI is a view of one state. transition() refuses any edge that is not in the graph and
// leaves the state unchanged.
#pragma once

#include <optional>
#include <string>

namespace cs::kiosk {

enum class SessionState {
  kAttract,
  kCapture,
  kAnnotate,
  kBuild,
  kPreview,
  kPrint,
  kTicket,
  kStaff
};
constexpr SessionState kAllSessionStates[] = {
    SessionState::kAttract, SessionState::kCapture, SessionState::kAnnotate, SessionState::kBuild,
    SessionState::kPreview, SessionState::kPrint,   SessionState::kTicket,   SessionState::kStaff};

const char* to_string(SessionState state);
std::optional<SessionState> parse_session_state(const std::string& name);
bool session_transition_allowed(SessionState from, SessionState to);

class SessionMachine {
 public:
  explicit SessionMachine(SessionState initial = SessionState::kAttract) : state_(initial) {}
  SessionState state() const { return state_; }
  // Moves along an edge of the graph; false (and `error` says why) for any other move.
  bool transition(SessionState to, std::string* error = nullptr);

 private:
  SessionState state_;
};

}  // namespace cs::kiosk
