// Display and touch-input backends: names, clean failures where the hardware is missing, and the
// script backend's replay of a touch script.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include <GLES3/gl3.h>

#include "touch_ui/gl/display.h"
#include "touch_ui/gl/touch_input.h"

namespace cs::touch_ui {
namespace {

TEST(DisplayBackends, RegisteredByNameAndUnknownNamesListTheKnownOnes) {
  const std::vector<std::string> names = display_backends();
  EXPECT_NE(std::find(names.begin(), names.end(), "offscreen"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "kms"), names.end());
  auto d = create_display("hologram");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("unknown display backend 'hologram'"), std::string::npos);
  EXPECT_NE(d.error().message.find("offscreen"), std::string::npos);
  EXPECT_EQ(d.error().code, render::RenderErrc::kUnknownBackend);
}

// As every registry of the kiosk: a name is registered once, and the first factory stays.
TEST(DisplayBackends, ANameIsRegisteredOnce) {
  int made = 0;
  auto stand_in = [&made](const DisplayOptions&) -> render::Expected<std::unique_ptr<Display>> {
    ++made;
    return cs::Unexpected(render::Error{render::RenderErrc::kNoDevice, "stand-in display"});
  };
  EXPECT_FALSE(register_display_backend("offscreen", stand_in));
  EXPECT_FALSE(register_display_backend("", stand_in));
  EXPECT_TRUE(register_display_backend("backends-test-display", stand_in));
  EXPECT_FALSE(register_display_backend("backends-test-display", stand_in));
  EXPECT_EQ(create_display("backends-test-display").error().message, "stand-in display");
  EXPECT_EQ(made, 1);
  EXPECT_FALSE(register_touch_input("script", [](const TouchInputOptions&) {
    return render::Expected<std::unique_ptr<TouchInput>>(
        cs::Unexpected(render::Error{render::RenderErrc::kNoDevice, "stand-in input"}));
  }));
}

TEST(DisplayBackends, OffscreenHasItsSizeAndReadsBack) {
  auto d = create_display("offscreen", {64, 48, 4});
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ((*d)->width(), 64);
  EXPECT_EQ((*d)->height(), 48);
  ASSERT_TRUE((*d)->begin_frame());
  glClearColor(0, 1, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ASSERT_TRUE((*d)->end_frame());
  auto f = (*d)->read_frame();
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->size(), cv::Size(64, 48));
  EXPECT_EQ(f->at<cv::Vec4b>(10, 10), cv::Vec4b(0, 255, 0, 255));
  EXPECT_FALSE(create_display("offscreen", {0, 48, 0}));
}

TEST(DisplayBackends, KmsFailsCleanlyWithoutTheCardNode) {
  const std::string node = "/dev/dri/card0";
  if (std::filesystem::exists(node)) GTEST_SKIP() << node << " exists on this machine";
  auto d = create_display("kms", {});
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message,
            "kms display: cannot open /dev/dri/card0: No such file or directory");
  EXPECT_EQ(d.error().code, render::RenderErrc::kNoDevice);
}

TEST(TouchInputs, LibinputFailsCleanlyWithoutASeatOrTouchDevice) {
  if (std::filesystem::exists("/dev/input")) GTEST_SKIP() << "/dev/input exists here";
  auto in = create_touch_input("libinput", {});
  ASSERT_FALSE(in);
  EXPECT_EQ(in.error().message.rfind("libinput input: ", 0), 0u) << in.error().message;
  auto unknown = create_touch_input("telepathy", {});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("script"), std::string::npos);
}

std::vector<kiosk::TouchEvent> parse(const std::string& text) {
  auto events = kiosk::parse_touch_script(text, "t.touch");
  EXPECT_TRUE(events) << events.error().message;
  return events ? *events : std::vector<kiosk::TouchEvent>{};
}

TEST(TouchInputs, ScriptReplaysTouchesInTimeAndChecksWaitAndExpect) {
  TouchInputOptions o;
  o.script = parse(
      "0 down 0 100 200\n40 move 0 110 210\n60 up 0\n80 tap 5 6\n"
      "90 wait annotate\n100 press make_it\n110 expect preview\n");
  o.script_name = "t.touch";
  o.wait_timeout = std::chrono::milliseconds(3000);
  auto in = create_touch_input("script", o);
  ASSERT_TRUE(in) << in.error().message;
  std::vector<InputEvent> got;
  const auto t0 = std::chrono::steady_clock::now();
  while (got.size() < 5) ASSERT_TRUE((*in)->poll(got, std::chrono::milliseconds(200)));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(ms, 75);  // the tap is due at 80 ms
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[0].kind, InputEvent::kDown);
  EXPECT_EQ(got[0].x, 100);
  EXPECT_EQ(got[1].kind, InputEvent::kMove);
  EXPECT_EQ(got[1].y, 210);
  EXPECT_EQ(got[2].kind, InputEvent::kUp);
  EXPECT_EQ(got[3].kind, InputEvent::kDown);
  EXPECT_EQ(got[4].kind, InputEvent::kUp);
  // Blocked on `wait annotate` until the UI shows it.
  got.clear();
  ASSERT_TRUE((*in)->poll(got, std::chrono::milliseconds(150)));
  EXPECT_TRUE(got.empty());
  (*in)->state_shown(kiosk::SessionState::kAnnotate);
  while (got.empty()) ASSERT_TRUE((*in)->poll(got, std::chrono::milliseconds(200)));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].kind, InputEvent::kPress);
  EXPECT_EQ(got[0].action, kiosk::UiAction::kMakeIt);
  // `expect preview` fails while annotate is shown: the input ends with FILE:LINE.
  got.clear();
  EXPECT_FALSE((*in)->poll(got, std::chrono::milliseconds(200)));
  EXPECT_EQ((*in)->error(), "t.touch:7: expected `preview`, the kiosk shows `annotate`");
}

TEST(TouchInputs, ScriptWaitGivesUpAfterItsTimeout) {
  TouchInputOptions o;
  o.script = parse("0 wait ticket\n");
  o.script_name = "t.touch";
  o.wait_timeout = std::chrono::milliseconds(100);
  auto in = create_touch_input("script", o);
  ASSERT_TRUE(in);
  std::vector<InputEvent> got;
  bool alive = true;
  for (int i = 0; i < 20 && alive; ++i) alive = (*in)->poll(got, std::chrono::milliseconds(50));
  EXPECT_FALSE(alive);
  EXPECT_EQ((*in)->error(),
            "t.touch:1: timed out waiting for `ticket` (the kiosk shows `attract`)");
}

}  // namespace
}  // namespace cs::touch_ui
