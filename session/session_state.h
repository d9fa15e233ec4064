// The kiosk session state machine (docs/session.md has the graph). Every screen of the touch
// UI is a view of one state. transition() refuses any edge that is not in the graph and
// leaves the state unchanged.
#pragma once

#include <optional>
#include <string>

#include "common/expected.h"

namespace cs::kiosk {

// How the session contract fails: a move the graph does not have, a touch script that is not one.
enum class SessionErrc { kNotAnEdge, kBadScript };
using SessionError = cs::Error<SessionErrc>;
template <class T>
using SessionExpected = cs::Expected<T, SessionError>;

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
  // Moves along an edge of the graph; any other move is refused (kNotAnEdge, saying which) and
  // the state stays.
  SessionExpected<void> transition(SessionState to);

 private:
  SessionState state_;
};

}  // namespace cs::kiosk
