// Runs `creatureshop build` (docs: shared/contracts/cli.md) in a child process in its own
// process group, so that a pipeline crash, hang or runaway allocation cannot take the
// kiosk down: the daemon only sees an outcome.
//
// The build is made printable for BuildRequest::print (--printer, and for a full-colour
// profile --icc-profile and --colour-boost when configured).
//
// For a filament printer (printer.driver = marlin, BuildRequest::filament set) a built model
// then goes through two more child processes, each under a time limit and rlimits:
//   paint  (forked): the printable toy, creature_print.obj + creature_print_texture.png (in
//          printer millimetres, z up, as built: no transform here) -> quantised to the loaded
//          filaments, painted, written as painted.3mf (paint.log);
//          then the filament preview, filament_preview.png + .json (the toy in full colour
//          next to the same view in the filament colours, EGL MeshRenderer, rendered by the
//          creatureshop-filament-preview helper the child starts: a fork of a process that
//          holds an EGL context cannot use EGL). A preview that
//          cannot be rendered is a warning (BuildResult::warnings), never a failed build;
//   slice  (PrusaSlicer CLI, pipeline/print/prusa_slicer.h): painted.3mf + the shipped
//          profile -> creature.gcode (slice.log),
// and the slicer's estimates go to slice.json, read back with read_slice_estimate(). A
// failure or timeout of either is the build's outcome, with a message naming the stage.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/kiosk_config.h"
#include "printer_link/job_queue.h"
#include "session/session_ui.h"

namespace cs::kiosk {

struct FilamentSliceRequest {
  std::vector<FilamentColour> filaments;  // 2-5, T0 first
  std::string slicer = "/usr/bin/prusa-slicer";
  std::string profile_ini;  // printer_link/profiles/creatureshop_marlin_mmu5.ini
  std::chrono::milliseconds paint_timeout{120000};
  std::uint64_t paint_address_space_bytes = std::uint64_t(4) << 30;
  std::chrono::milliseconds slice_timeout{600000};
  double min_region_area_mm2 = 4.0;  // filament_quantisation.h
  double min_region_width_mm = 1.0;
  // The preview, rendered in the paint child after painted.3mf is written. Its time limit
  // starts when the painting is done; past it the child is killed and the build goes on.
  bool render_preview = true;
  // The program that renders it (firmware_host/filament_preview_main.cpp) in a fresh process:
  // "" = creatureshop-filament-preview beside the running executable.
  std::string preview_command;
  std::chrono::milliseconds preview_timeout{60000};
  int preview_panel_px = 480;  // filament_preview.png is 2 x this wide, 70 + this high
};

// What the slicer estimated for the G-code (from its `; estimated printing time` and
// `; filament used` comments), stored with the job and used for the ticket's ready time.
struct SliceEstimate {
  double print_time_s = 0;
  double filament_g = 0, filament_mm = 0;  // all extruders together
  int tool_changes = 0;
  std::string gcode_path;  // out_dir/creature.gcode: the print job's document
};

// What the toy is made printable for: `creatureshop build --printer` and, for a full-colour
// profile (printer_rules(printer).full_colour), --icc-profile and --colour-boost when set.
struct PrintProfileRequest {
  PrinterProfile printer = PrinterProfile::kFdm;  // the CLI's own default
  std::string icc_profile;                        // "" = not passed
  std::optional<double> colour_boost;             // 0..1; unset = not passed
};

struct BuildRequest {
  std::string command;  // path of the `creatureshop` executable
  std::string drawing, annotations, out_dir;
  double print_height_mm = 80;
  PrintProfileRequest print;
  int threads = 2;
  std::chrono::milliseconds timeout{300000};
  std::string log_path;           // the worker's stdout and stderr
  std::function<void()> on_wait;  // called every ~50 ms while waiting (watchdog heartbeat)
  std::optional<FilamentSliceRequest> filament;  // set: paint and slice after the build
};

struct BuildResult {
  enum Outcome { kBuilt, kRejected, kFailed, kCrashed, kTimedOut, kNotStarted };
  Outcome outcome = kNotStarted;
  int exit_code = -1;
  int signal = 0;
  std::string message;                 // for staff and logs; never contains drawing content
  std::string stage;                   // where it ended: "build", "paint" or "slice"
  std::optional<SliceEstimate> slice;  // kBuilt with a filament request: the estimates
  std::vector<std::string> warnings;   // what did not stop the build (no filament preview)
};
const char* to_string(BuildResult::Outcome outcome);

BuildResult run_build(const BuildRequest& request);

// The print profile of the kiosk's configuration (print.profile or the driver's, print.icc_profile,
// print.colour_boost).
PrintProfileRequest print_profile_request(const KioskConfig& config);
// The `creatureshop build` command line of a request (argv[0] = request.command).
std::vector<std::string> build_arguments(const BuildRequest& request);

// The filament request of a kiosk configured for a filament printer (printer.driver =
// marlin): filaments, slicer, profile and timeouts.slice_s; nullopt for other drivers.
std::optional<FilamentSliceRequest> filament_slice_request(const KioskConfig& config);
// The print document of a build folder for the configured driver: creature.gcode for a
// filament printer, creature.3mf otherwise.
std::string print_document(const KioskConfig& config, const std::string& out_dir);

// filament_preview.json of a build folder (written with filament_preview.png): what the
// kiosk's preview screen shows next to the image.
struct FilamentPreviewInfo {
  struct Swatch {
    std::string name;
    std::array<std::uint8_t, 3> srgb{};
    double area_share = 0;  // of the toy's surface, 0..1
  };
  std::vector<Swatch> used;  // the filaments the toy prints in, T0 first (unused ones left out)
  int panel_px = 0, panel_top = 0;  // image rows panel_top.. hold the two panels side by side
  std::array<std::uint8_t, 3> background{};  // sRGB of the panels' background
};
std::optional<FilamentPreviewInfo> read_filament_preview_info(const std::string& out_dir,
                                                              std::string* error);
// The same as the preview screen's view of it: nullopt unless both filament_preview.png and a
// well-formed filament_preview.json are there.
std::optional<FilamentPreview> read_filament_preview(const std::string& out_dir);

// report.json's `print` block of a build folder (shared/contracts/cli.md): what the staff
// screen and the print ticket need to know about the printable toy. nullopt and a reason when
// report.json is missing or has no well-formed print block.
std::optional<printer::ToyChecks> read_toy_checks(const std::string& out_dir, std::string* error);

// slice.json of a build folder (written by run_build after slicing); nullopt and a reason
// when it is missing or malformed.
std::optional<SliceEstimate> read_slice_estimate(const std::string& out_dir, std::string* error);

}  // namespace cs::kiosk
