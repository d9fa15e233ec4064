// The daemon maps its configuration onto the touch UI's options.
#include "firmware_host/touch_ui_options.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace cs::kiosk {
namespace {

TEST(TouchUiTest, OptionsComeFromTheKioskConfig) {
  KioskConfig k;
  ASSERT_TRUE(
      parse_kiosk_config("screen.width_px = 1280\nscreen.height_px = 800\nscreen.width_mm = 217\n"
                         "screen.height_mm = 136\ntimeouts.idle_s = 45\ntimeouts.ticket_s = 20\n",
                         "kiosk.conf", &k)
          .empty());
  const touch_ui::TouchUiOptions o = touch_ui_options(k);
  EXPECT_EQ(o.display, "kms");
  EXPECT_EQ(o.input, "libinput");
  EXPECT_EQ(o.display_options.width, 1280);
  EXPECT_EQ(o.screen.height_px, 800);
  EXPECT_EQ(o.screen.width_mm, 217);
  EXPECT_EQ(o.screen.height_mm, 136);
  EXPECT_EQ(o.idle_timeout_s, 45);
  EXPECT_EQ(o.ticket_timeout_s, 20);
  EXPECT_EQ(o.input_options.wait_timeout, std::chrono::milliseconds(90000));
  // On this machine the kiosk's backends are absent: a clean error, no UI.
  if (!std::filesystem::exists("/dev/dri/card0")) {
    auto ui = touch_ui::make_touch_ui(o);
    ASSERT_FALSE(ui);
    EXPECT_NE(ui.error().message.find("kms display: cannot open /dev/dri/card0"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace cs::kiosk
