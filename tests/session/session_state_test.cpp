#include <gtest/gtest.h>

#include <set>

#include "session/session_state.h"

using namespace cs::kiosk;
using S = SessionState;

TEST(SessionState, OnlyTheEdgesOfTheDocumentedGraphAreAllowed) {
  // docs/session.md, written out independently of the code.
  std::set<std::pair<S, S>> legal = {
      {S::kAttract, S::kCapture},  {S::kCapture, S::kAnnotate}, {S::kCapture, S::kAttract},
      {S::kAnnotate, S::kBuild},   {S::kAnnotate, S::kCapture}, {S::kAnnotate, S::kAttract},
      {S::kBuild, S::kPreview},    {S::kBuild, S::kAnnotate},   {S::kPreview, S::kPrint},
      {S::kPreview, S::kAnnotate}, {S::kPreview, S::kAttract},  {S::kPrint, S::kTicket},
      {S::kPrint, S::kPreview},    {S::kTicket, S::kAttract},   {S::kStaff, S::kAttract}};
  for (S s : kAllSessionStates)
    if (s != S::kBuild && s != S::kStaff) legal.insert({s, S::kStaff});
  int refused = 0;
  for (S from : kAllSessionStates) {
    for (S to : kAllSessionStates) {
      SessionMachine m(from);
      const auto moved = m.transition(to);
      const bool ok = moved.has_value();
      EXPECT_EQ(ok, legal.count({from, to}) > 0) << to_string(from) << " -> " << to_string(to);
      if (!ok) {
        ++refused;
        EXPECT_EQ(m.state(), from);  // refused: unchanged
        EXPECT_EQ(moved.error().code, SessionErrc::kNotAnEdge);
        EXPECT_NE(moved.error().message.find("illegal"), std::string::npos);
      } else {
        EXPECT_EQ(m.state(), to);
      }
    }
  }
  EXPECT_EQ(refused, 64 - static_cast<int>(legal.size()));
}

TEST(SessionState, AWholeSessionWalksTheGraph) {
  SessionMachine m;
  for (S s :
       {S::kCapture, S::kAnnotate, S::kBuild, S::kPreview, S::kPrint, S::kTicket, S::kAttract})
    ASSERT_TRUE(m.transition(s)) << to_string(s);
  EXPECT_FALSE(m.transition(S::kPrint));  // no printing from attract
  EXPECT_FALSE(m.transition(S::kBuild));
  EXPECT_EQ(m.state(), S::kAttract);
}

TEST(SessionState, NamesRoundTrip) {
  for (S s : kAllSessionStates) EXPECT_EQ(parse_session_state(to_string(s)), s);
  EXPECT_FALSE(parse_session_state("printing"));
}
