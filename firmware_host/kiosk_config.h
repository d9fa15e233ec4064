// /etc/creatureshop/kiosk.conf: one `key = value` per line, `#` comments. The keys and their
// defaults are documented in docs/session.md. A bad line never stops the kiosk: it is
// reported (FILE:LINE: what) and the default is kept.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/print/printer_profile.h"

namespace cs::kiosk {

// One loaded filament of a multi-material printer (printer.driver = marlin): a name and its
// colour as sRGB. `print.filaments` lists them in extruder order: T0 first.
struct FilamentColour {
  std::string name;
  std::array<std::uint8_t, 3> srgb{};  // R, G, B
};
// "white:f4f4f4, red:c0282d" (NAME:RRGGBB, '#' before the hex digits allowed outside
// kiosk.conf, where it starts a comment) -> 2 to 5 filaments; false (out untouched) otherwise.
bool parse_filament_list(const std::string& text, std::vector<FilamentColour>* out);

struct KioskConfig {
  int screen_width_px = 1920, screen_height_px = 1080;
  double screen_width_mm = 344, screen_height_mm = 194;
  int idle_timeout_s = 90;
  int build_timeout_s = 300;
  int ticket_timeout_s = 60;
  std::string printer_backend = "libusb";
  std::string printer_driver = "ipp";
  std::string printer_usb_id;        // "VVVV:PPPP[:SERIAL]", empty = first IPP-USB printer
  std::string printer_fake_options;  // "HOST:PORT[,delay_ms=N]" for the fake backend
  // X, Y, Z in mm; used when the printer does not report printer-volume-supported. 0 = none.
  double printer_build_volume_mm[3] = {0, 0, 0};
  double print_height_mm = 80;
  // 60 to 100 mm: at 60 mm or more no toy fits the small-parts cylinder (57.1 mm deep) whole.
  double print_min_height_mm = 60;  // scaled down to fit below this: refused
  int print_daily_cap = 40;
  bool print_staff_approval = false;
  int print_minutes_per_job = 120;
  // Filament printers (printer.driver = marlin): loaded filaments, slicer and its profile.
  std::vector<FilamentColour> print_filaments;
  std::string print_slicer = "/usr/bin/prusa-slicer";
  std::string print_slicer_profile =
      "/usr/share/creatureshop/profiles/creatureshop_marlin_mmu5.ini";
  int slice_timeout_s = 600;
  // The printer technology the toy is made printable for (`creatureshop build --printer`: wall
  // minimums, colour). Unset: printer_profile() picks it from printer.driver.
  std::optional<PrinterProfile> print_profile;
  // Full-colour profiles (polyjet, binder-jet) only: the printer's ICC profile for the texture's
  // soft-proof (--icc-profile; "" = the build's own default) and the saturation/lightness boost
  // (--colour-boost, 0..1; unset = the profile's default).
  std::string print_icc_profile;
  std::optional<double> print_colour_boost;
  std::string staff_pin_hash;  // sha256:SALT_HEX:HASH_HEX
  int retention_hours = 72;
  // "": the `creatureshop` beside the running kiosk (a build tree, /usr/bin), else
  // /usr/bin/creatureshop.
  std::string pipeline_command;
  int pipeline_threads = 2;
  std::string camera_backend = "libcamera";
  std::string camera_device;
  std::string camera_calibration = "/etc/creatureshop/camera.yaml";  // missing: no undistort
  std::string ui_backend = "touch";  // "touch" (touch_ui/gl) or "script" (a touch script)
  // ui.backend = touch: the touch UI's display and touch input backends (touch_ui/gl).
  std::string ui_display = "kms";     // "kms" or "offscreen"
  std::string ui_input = "libinput";  // "libinput" or "script" (needs --touch-script)
  std::string state_dir = "/var/lib/creatureshop";
};

// print.profile, or when it is unset the profile of printer.driver: fdm for a filament printer
// (marlin), polyjet for an IPP (full-colour) printer.
PrinterProfile printer_profile(const KioskConfig& config);

// Parses `text` (named `file` in messages) over `config`; returns the problems found.
std::vector<std::string> parse_kiosk_config(const std::string& text, const std::string& file,
                                            KioskConfig* config);
// Reads and parses a file; a missing file is one problem, the defaults stay.
std::vector<std::string> load_kiosk_config(const std::string& path, KioskConfig* config);

// Staff PIN, stored as "sha256:SALT_HEX:HASH_HEX" with HASH = SHA-256(salt bytes || PIN).
std::string hash_staff_pin(const std::string& pin);  // fresh random salt
bool verify_staff_pin(const std::string& stored, const std::string& pin);

}  // namespace cs::kiosk
