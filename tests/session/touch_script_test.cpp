// Touch scripts: parsing (every malformed line is refused with FILE:LINE), the documented
// button layout, and replay through ScriptedUi (taps, swipes, press, wait, expect).
#include "session/touch_script.h"

#include <gtest/gtest.h>

#include <chrono>

using namespace std::chrono_literals;
using cs::kiosk::parse_touch_script;
using cs::kiosk::screen_button_at;
using cs::kiosk::ScriptedUi;
using cs::kiosk::SessionErrc;
using cs::kiosk::SessionState;
using cs::kiosk::TouchEvent;
using cs::kiosk::UiAction;

namespace {

ScriptedUi make_ui(const std::string& text, std::chrono::milliseconds wait_timeout = 2s) {
  auto events = parse_touch_script(text, "s.touch");
  EXPECT_TRUE(events.has_value()) << events.error().message;
  ScriptedUi::Options options;
  options.wait_timeout = wait_timeout;
  return ScriptedUi(events.value_or(std::vector<TouchEvent>{}), "s.touch", options);
}

TEST(TouchScript, ParsesEveryEventKind) {
  auto events = parse_touch_script(
      "# comment\n\n0 down 0 960 540\n16 move 0 970 548  # trailing\n33 up 0\n100 tap 1200 900\n"
      "120 press make_it\n500 wait annotate\n600 expect preview\n",
      "s.touch");
  ASSERT_TRUE(events) << events.error().message;
  ASSERT_EQ(events->size(), 7u);
  EXPECT_EQ((*events)[0].kind, TouchEvent::kDown);
  EXPECT_EQ((*events)[0].x, 960);
  EXPECT_EQ((*events)[0].line, 3);
  EXPECT_EQ((*events)[1].t_ms, 16);
  EXPECT_EQ((*events)[2].kind, TouchEvent::kUp);
  EXPECT_EQ((*events)[3].y, 900);
  EXPECT_EQ((*events)[4].action, UiAction::kMakeIt);
  EXPECT_EQ((*events)[5].state, SessionState::kAnnotate);
  EXPECT_EQ((*events)[6].kind, TouchEvent::kExpect);
}

// The staff events stand for the UI's PIN pad and staff screen: each reports its action and
// the matching take_*() has its payload, once.
TEST(ScriptedUi, PinAndStaffEventsReportTheirActionAndPayload) {
  ScriptedUi ui = make_ui("0 pin 004711\n0 staff reprint 7\n0 staff approve 9\n0 staff exit\n");
  ui.show(SessionState::kAttract, "");
  EXPECT_EQ(ui.next_action(100ms), UiAction::kStaffPin);
  EXPECT_EQ(ui.take_pin(), "004711");
  EXPECT_EQ(ui.take_pin(), "");  // taken
  EXPECT_EQ(ui.next_action(100ms), UiAction::kStaffCommand);
  auto command = ui.take_staff_command();
  EXPECT_EQ(command.verb, cs::kiosk::StaffCommand::Verb::kReprint);
  EXPECT_EQ(command.job_id, 7);
  EXPECT_EQ(ui.next_action(100ms), UiAction::kStaffCommand);
  command = ui.take_staff_command();
  EXPECT_EQ(command.verb, cs::kiosk::StaffCommand::Verb::kApprove);
  EXPECT_EQ(command.job_id, 9);
  EXPECT_EQ(ui.next_action(100ms), UiAction::kStaffCommand);
  EXPECT_EQ(ui.take_staff_command().verb, cs::kiosk::StaffCommand::Verb::kExit);
  EXPECT_EQ(ui.next_action(100ms), UiAction::kEnd);
  // Messages and viewfinder frames are counted for the report.
  ui.show(SessionState::kCapture, "Hold the page still");
  ui.show_viewfinder(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)));
  ui.show_viewfinder(cv::Mat());
  EXPECT_EQ(ui.messages(), std::vector<std::string>{"Hold the page still"});
  EXPECT_EQ(ui.viewfinder_frames(), 1);
}

TEST(TouchScript, MalformedLinesAreRefusedWithFileAndLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"0 tap 1 2\nx tap 1 2\n", "s.touch:2: time"},
      {"0 jump 1 2\n", "s.touch:1: unknown event `jump`"},
      {"0 tap 1\n", "s.touch:1: tap needs"},
      {"0 down 12 1 2\n", "s.touch:1: down needs"},  // finger ids are 0-9
      {"0 up\n", "s.touch:1: up needs"},
      {"0 press launch\n", "s.touch:1: unknown button `launch`"},
      {"0 wait heaven\n", "s.touch:1: unknown state `heaven`"},
      {"10 tap 1 2\n5 tap 1 2\n", "s.touch:2: time goes backwards"},
      {"5\n", "s.touch:1: expected"},
      {"0 tap 1 99999999999999999999\n", "s.touch:1: tap needs"},
      {"0 pin 12a4\n", "s.touch:1: pin needs"},
      {"0 pin\n", "s.touch:1: pin needs"},
      {"0 staff reprint\n", "s.touch:1: staff needs"},
      {"0 staff exit 3\n", "s.touch:1: staff needs"},
      {"0 staff launch 3\n", "s.touch:1: staff needs"},
      {"0 staff cancel 0\n", "s.touch:1: staff needs"},
  };
  for (const auto& [text, want] : cases) {
    const auto events = parse_touch_script(text, "s.touch");
    ASSERT_FALSE(events) << text;
    EXPECT_EQ(events.error().code, SessionErrc::kBadScript);
    const std::string& error = events.error().message;
    EXPECT_EQ(error.rfind(want, 0), 0u) << "got `" << error << "` for " << text;
  }
}

TEST(TouchScript, ButtonLayoutIsTheDocumentedOne) {
  const int w = 1920, h = 1080;
  EXPECT_EQ(screen_button_at(SessionState::kAttract, 5, 5, w, h), UiAction::kTouch);
  EXPECT_EQ(screen_button_at(SessionState::kCapture, 960, 1000, w, h), UiAction::kShutter);
  EXPECT_EQ(screen_button_at(SessionState::kCapture, 960, 500, w, h), UiAction::kNone);
  EXPECT_EQ(screen_button_at(SessionState::kCapture, 20, 20, w, h), UiAction::kCancel);
  EXPECT_EQ(screen_button_at(SessionState::kAnnotate, 100, 1000, w, h), UiAction::kRetake);
  EXPECT_EQ(screen_button_at(SessionState::kAnnotate, 1800, 1000, w, h), UiAction::kMakeIt);
  EXPECT_EQ(screen_button_at(SessionState::kAnnotate, 960, 1000, w, h), UiAction::kNone);
  EXPECT_EQ(screen_button_at(SessionState::kPreview, 100, 1000, w, h), UiAction::kChange);
  EXPECT_EQ(screen_button_at(SessionState::kPreview, 1800, 1000, w, h), UiAction::kPrint);
  EXPECT_EQ(screen_button_at(SessionState::kPreview, 20, 20, w, h), UiAction::kNone);
  EXPECT_EQ(screen_button_at(SessionState::kTicket, 960, 1000, w, h), UiAction::kDone);
  EXPECT_EQ(screen_button_at(SessionState::kBuild, 960, 1000, w, h), UiAction::kNone);
  EXPECT_EQ(screen_button_at(SessionState::kAttract, -1, 5, w, h), UiAction::kNone);
  EXPECT_EQ(screen_button_at(SessionState::kTicket, 960, 1080, w, h), UiAction::kNone);
}

TEST(ScriptedUi, TapsAndPressesBecomeTheButtonsOfTheShownScreen) {
  auto ui = make_ui(
      "0 down 3 500 500\n5 up 3\n"                         // a touch on attract
      "10 down 0 960 1000\n15 move 0 1300 700\n20 up 0\n"  // a swipe from the shutter: nothing
      "25 tap 960 500\n"                                   // no button there
      "30 tap 960 1000\n"                                  // shutter
      "40 press make_it\n");
  ui.show(SessionState::kAttract, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kTouch);
  ui.show(SessionState::kCapture, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kShutter);
  ui.show(SessionState::kAnnotate, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kMakeIt);
  EXPECT_EQ(ui.next_action(1s), UiAction::kEnd);
  EXPECT_TRUE(ui.finished());
  EXPECT_TRUE(ui.error().empty()) << ui.error();
}

TEST(ScriptedUi, TimesAreHonouredAndAnEarlyTimeoutIsIdle) {
  auto ui = make_ui("300 press touch\n");
  ui.show(SessionState::kAttract, "");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ui.next_action(50ms), UiAction::kNone);  // not due yet: the child is idle
  EXPECT_EQ(ui.next_action(2s), UiAction::kTouch);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  EXPECT_GE(ms.count(), 290);
  EXPECT_LT(ms.count(), 1000);
}

TEST(ScriptedUi, WaitBlocksUntilTheStateAndTimesOutWithTheLine) {
  auto ui = make_ui("0 wait preview\n0 press print\n", 300ms);
  ui.show(SessionState::kAnnotate, "");
  EXPECT_EQ(ui.next_action(50ms), UiAction::kNone);
  ui.show(SessionState::kPreview, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kPrint);

  auto stuck = make_ui("0 press touch\n\n5 wait ticket\n", 200ms);
  stuck.show(SessionState::kPreview, "");
  EXPECT_EQ(stuck.next_action(1s), UiAction::kTouch);
  UiAction a = UiAction::kNone;
  for (int i = 0; i < 20 && a == UiAction::kNone; ++i) a = stuck.next_action(100ms);
  EXPECT_EQ(a, UiAction::kEnd);
  EXPECT_EQ(stuck.error(), "s.touch:3: timed out waiting for `ticket` (the kiosk shows `preview`)");
}

TEST(ScriptedUi, ExpectFailsOnTheWrongScreenAndRewindStartsOver) {
  auto ui = make_ui("0 expect capture\n0 press shutter\n");
  ui.show(SessionState::kAttract, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kEnd);
  EXPECT_EQ(ui.error(), "s.touch:1: expected `capture`, the kiosk shows `attract`");
  ui.rewind();
  EXPECT_TRUE(ui.error().empty());
  ui.show(SessionState::kCapture, "");
  EXPECT_EQ(ui.next_action(1s), UiAction::kShutter);
  ASSERT_EQ(ui.shown().size(), 1u);  // rewind forgets the screens of the previous session
}

}  // namespace
