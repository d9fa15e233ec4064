#include "session/session_state.h"

namespace cs::kiosk {

const char* to_string(SessionState state) {
  switch (state) {
    case SessionState::kAttract:
      return "attract";
    case SessionState::kCapture:
      return "capture";
    case SessionState::kAnnotate:
      return "annotate";
    case SessionState::kBuild:
      return "build";
    case SessionState::kPreview:
      return "preview";
    case SessionState::kPrint:
      return "print";
    case SessionState::kTicket:
      return "ticket";
    case SessionState::kStaff:
      return "staff";
  }
  return "unknown";
}

std::optional<SessionState> parse_session_state(const std::string& name) {
  for (SessionState s : kAllSessionStates)
    if (name == to_string(s)) return s;
  return std::nullopt;
}

bool session_transition_allowed(SessionState from, SessionState to) {
  using S = SessionState;
  if (to == S::kStaff) return from != S::kBuild && from != S::kStaff;
  switch (from) {
    case S::kAttract:
      return to == S::kCapture;
    case S::kCapture:
      return to == S::kAnnotate || to == S::kAttract;
    case S::kAnnotate:
      return to == S::kBuild || to == S::kCapture || to == S::kAttract;
    case S::kBuild:
      return to == S::kPreview || to == S::kAnnotate;
    case S::kPreview:
      return to == S::kPrint || to == S::kAnnotate || to == S::kAttract;
    case S::kPrint:
      return to == S::kTicket || to == S::kPreview;
    case S::kTicket:
      return to == S::kAttract;
    case S::kStaff:
      return to == S::kAttract;
  }
  return false;
}

SessionExpected<void> SessionMachine::transition(SessionState to) {
  if (!session_transition_allowed(state_, to))
    return cs::Unexpected(SessionError{
        SessionErrc::kNotAnEdge,
        std::string("illegal session transition ") + to_string(state_) + " -> " + to_string(to)});
  state_ = to;
  return {};
}

}  // namespace cs::kiosk
