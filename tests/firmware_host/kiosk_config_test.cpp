#include <gtest/gtest.h>

#include "firmware_host/kiosk_config.h"

using namespace cs::kiosk;

TEST(KioskConfig, DocumentedKeysAreRead) {
  KioskConfig c;
  auto problems = parse_kiosk_config(
      "# kiosk in the west wing\n"
      "screen.width_px = 1280\nscreen.height_px=800\n"
      "screen.width_mm = 217.5   # 10 inch\n"
      "timeouts.idle_s = 45\ntimeouts.build_s = 120\n"
      "printer.backend = fake\nprinter.usb_id = 04f9:2042:SN123\n"
      "print.height_mm = 60\nprint.daily_cap = 0\nprint.staff_approval = yes\n"
      "retention.hours = 48\nstate_dir = /tmp/k\n",
      "kiosk.conf", &c);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(c.screen_width_px, 1280);
  EXPECT_EQ(c.screen_height_px, 800);
  EXPECT_DOUBLE_EQ(c.screen_width_mm, 217.5);
  EXPECT_EQ(c.idle_timeout_s, 45);
  EXPECT_EQ(c.build_timeout_s, 120);
  EXPECT_EQ(c.printer_backend, "fake");
  EXPECT_EQ(c.printer_usb_id, "04f9:2042:SN123");
  EXPECT_DOUBLE_EQ(c.print_height_mm, 60);
  EXPECT_EQ(c.print_daily_cap, 0);
  EXPECT_TRUE(c.print_staff_approval);
  EXPECT_EQ(c.retention_hours, 48);
  EXPECT_EQ(c.state_dir, "/tmp/k");
  EXPECT_EQ(c.ticket_timeout_s, 60);  // untouched keys keep their defaults
}

// The daemon's camera, UI and build-volume keys; bad values keep the defaults.
TEST(KioskConfig, CameraUiAndBuildVolumeKeys) {
  KioskConfig c;
  auto problems = parse_kiosk_config(
      "camera.backend = file\ncamera.device = /srv/photos\n"
      "camera.calibration = /etc/cs/cam.yaml\nui.backend = script\n"
      "printer.build_volume_mm = 220, 220.5,250\nprint.min_height_mm = 65\n",
      "kiosk.conf", &c);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(c.camera_backend, "file");
  EXPECT_EQ(c.camera_device, "/srv/photos");
  EXPECT_EQ(c.camera_calibration, "/etc/cs/cam.yaml");
  EXPECT_EQ(c.ui_backend, "script");
  EXPECT_DOUBLE_EQ(c.printer_build_volume_mm[0], 220);
  EXPECT_DOUBLE_EQ(c.printer_build_volume_mm[1], 220.5);
  EXPECT_DOUBLE_EQ(c.printer_build_volume_mm[2], 250);
  EXPECT_DOUBLE_EQ(c.print_min_height_mm, 65);
  KioskConfig d;
  problems = parse_kiosk_config(
      "printer.build_volume_mm = 220,220\nprinter.build_volume_mm = 1,2,3,4\n"
      "printer.build_volume_mm = 0,100,100\nui.backend = vr\nprint.min_height_mm = 0\n",
      "k.conf", &d);
  EXPECT_EQ(problems.size(), 5u);
  EXPECT_EQ(d.printer_build_volume_mm[0], 0);  // unknown: nothing is checked
  EXPECT_EQ(d.ui_backend, "touch");
  EXPECT_DOUBLE_EQ(d.print_min_height_mm, 60);
}

// ui.backend = touch: the touch UI's display and input backends by name (touch_ui/gl's
// registries decide whether a name exists, when the UI starts).
TEST(KioskConfig, TouchUiBackendKeys) {
  KioskConfig c;
  EXPECT_EQ(c.ui_display, "kms");
  EXPECT_EQ(c.ui_input, "libinput");
  auto problems =
      parse_kiosk_config("ui.display = offscreen\nui.input = script\n", "kiosk.conf", &c);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(c.ui_display, "offscreen");
  EXPECT_EQ(c.ui_input, "script");
  problems = parse_kiosk_config("ui.display =\nui.input =   \n", "kiosk.conf", &c);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].rfind("kiosk.conf:1: ", 0), 0u) << problems[0];
  EXPECT_EQ(c.ui_display, "offscreen");  // kept
  EXPECT_EQ(c.ui_input, "script");
}

// The printer profile the toy is made printable for (--printer), and the full-colour keys; an
// unset profile is the driver's: fdm for a filament printer, polyjet for IPP.
TEST(KioskConfig, PrintProfileKeys) {
  KioskConfig c;
  EXPECT_FALSE(c.print_profile.has_value());
  EXPECT_EQ(printer_profile(c), cs::PrinterProfile::kPolyjet);  // printer.driver = ipp
  c.printer_driver = "marlin";
  EXPECT_EQ(printer_profile(c), cs::PrinterProfile::kFdm);
  auto problems = parse_kiosk_config(
      "print.profile = binder-jet\nprint.icc_profile = /etc/creatureshop/sandstone.icc\n"
      "print.colour_boost = 0.3\n",
      "kiosk.conf", &c);
  EXPECT_TRUE(problems.empty()) << problems.front();
  ASSERT_TRUE(c.print_profile.has_value());
  EXPECT_EQ(*c.print_profile, cs::PrinterProfile::kBinderJet);
  EXPECT_EQ(printer_profile(c), cs::PrinterProfile::kBinderJet);  // over the driver's
  EXPECT_EQ(c.print_icc_profile, "/etc/creatureshop/sandstone.icc");
  ASSERT_TRUE(c.print_colour_boost.has_value());
  EXPECT_DOUBLE_EQ(*c.print_colour_boost, 0.3);
  EXPECT_TRUE(parse_kiosk_config("print.profile = fdm\nprint.colour_boost = 0\n", "k", &c).empty());
  EXPECT_EQ(printer_profile(c), cs::PrinterProfile::kFdm);
  EXPECT_DOUBLE_EQ(c.print_colour_boost.value_or(-1), 0.0);

  // Bad values keep what was there; empty values go back to the defaults.
  problems = parse_kiosk_config(
      "print.profile = resin\nprint.profile = fdm polyjet\nprint.icc_profile = sandstone.icc\n"
      "print.colour_boost = 1.5\nprint.colour_boost = -0.1\nprint.colour_boost = lots\n",
      "k.conf", &c);
  ASSERT_EQ(problems.size(), 6u);
  EXPECT_EQ(problems[0], "k.conf:1: bad value for `print.profile`, keeping the default");
  EXPECT_EQ(problems[2], "k.conf:3: bad value for `print.icc_profile`, keeping the default");
  EXPECT_EQ(*c.print_profile, cs::PrinterProfile::kFdm);
  EXPECT_EQ(c.print_icc_profile, "/etc/creatureshop/sandstone.icc");
  EXPECT_DOUBLE_EQ(c.print_colour_boost.value_or(-1), 0.0);
  problems = parse_kiosk_config("print.profile =\nprint.icc_profile =\nprint.colour_boost =\n",
                                "k.conf", &c);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_FALSE(c.print_profile.has_value());
  EXPECT_EQ(printer_profile(c), cs::PrinterProfile::kFdm);  // marlin's
  EXPECT_EQ(c.print_icc_profile, "");
  EXPECT_FALSE(c.print_colour_boost.has_value());
}

TEST(KioskConfig, BadLinesAreReportedAndDefaultsKept) {
  KioskConfig c;
  auto problems = parse_kiosk_config(
      "screen.width_px = wide\n"
      "print.height_mm = -3\n"
      "printer.backend = bluetooth\n"
      "colour = blue\n"
      "just some words\n"
      "timeouts.idle_s = 99999999999999999999\n"
      "print.staff_approval = maybe\n",
      "k.conf", &c);
  ASSERT_EQ(problems.size(), 7u);
  EXPECT_EQ(problems[0], "k.conf:1: bad value for `screen.width_px`, keeping the default");
  EXPECT_EQ(problems[3], "k.conf:4: unknown key `colour`");
  EXPECT_EQ(problems[4], "k.conf:5: expected `key = value`");
  const KioskConfig defaults;
  EXPECT_EQ(c.screen_width_px, defaults.screen_width_px);
  EXPECT_DOUBLE_EQ(c.print_height_mm, defaults.print_height_mm);
  EXPECT_EQ(c.printer_backend, defaults.printer_backend);
  EXPECT_EQ(c.idle_timeout_s, defaults.idle_timeout_s);
  EXPECT_FALSE(c.print_staff_approval);
  EXPECT_EQ(load_kiosk_config("/nonexistent/kiosk.conf", &c).size(), 1u);
}

TEST(KioskConfig, StaffPinIsStoredSaltedAndHashed) {
  const std::string a = hash_staff_pin("4711"), b = hash_staff_pin("4711");
  EXPECT_EQ(a.rfind("sha256:", 0), 0u);
  EXPECT_EQ(a.size(), 7 + 32 + 1 + 64);
  EXPECT_NE(a, b);  // fresh salt each time
  EXPECT_EQ(a.find("4711"), std::string::npos);
  EXPECT_TRUE(verify_staff_pin(a, "4711"));
  EXPECT_TRUE(verify_staff_pin(b, "4711"));
  EXPECT_FALSE(verify_staff_pin(a, "4712"));
  EXPECT_FALSE(verify_staff_pin(a, ""));
  EXPECT_FALSE(verify_staff_pin("sha256:zz:00", "4711"));
  EXPECT_FALSE(verify_staff_pin("", "4711"));
  KioskConfig c;
  EXPECT_TRUE(parse_kiosk_config("staff.pin_hash = " + a + "\n", "k", &c).empty());
  EXPECT_TRUE(verify_staff_pin(c.staff_pin_hash, "4711"));
  EXPECT_EQ(parse_kiosk_config("staff.pin_hash = 4711\n", "k", &c).size(), 1u);  // no clear PINs
}

TEST(KioskConfig, PinHashMatchesAnIndependentSha256) {
  // python3: hashlib.sha256(bytes([0xab, 0xcd]) + b"1234").hexdigest()
  const std::string stored =
      "sha256:abcd:bf845f3e2808e822021d230c1c619efa3684c1446e2cd9e094914c652896e64d";
  EXPECT_TRUE(verify_staff_pin(stored, "1234"));
  EXPECT_FALSE(verify_staff_pin(stored, "1235"));
}

#include <fstream>
#include <regex>
#include <sstream>

TEST(KioskConfig, EveryKeyDocumentedInSessionMdIsKnown) {
  std::ifstream in(std::string(CS_SOURCE_DIR) + "/docs/session.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const auto start = text.find("## Configuration");
  const auto end = text.find("\n## ", start + 1);
  ASSERT_NE(start, std::string::npos);
  const std::string section = text.substr(start, end - start);
  const std::regex row("\n\\| (`[a-z_.]+`(, `[a-z_.]+`)*) \\|");
  const std::regex key("`([a-z_.]+)`");
  int keys = 0;
  for (auto it = std::sregex_iterator(section.begin(), section.end(), row);
       it != std::sregex_iterator(); ++it) {
    const std::string cell = (*it)[1];
    for (auto k = std::sregex_iterator(cell.begin(), cell.end(), key); k != std::sregex_iterator();
         ++k) {
      KioskConfig c;
      auto problems = parse_kiosk_config((*k)[1].str() + " = \n", "doc", &c);
      for (const auto& p : problems) EXPECT_EQ(p.find("unknown key"), std::string::npos) << p;
      ++keys;
    }
  }
  EXPECT_GE(keys, 20);
}
