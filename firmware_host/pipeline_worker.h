// Runs `creatureshop build` (docs: shared/contracts/cli.md) in a child process in its own
// process group, so that a pipeline crash, hang or runaway allocation cannot take the
// kiosk down: the daemon only sees an outcome.
//
// For a filament printer (printer.driver = marlin, BuildRequest::filament set) a built model
// then goes through two more child processes, each under a time limit and rlimits:
//   paint  (forked): creature.obj + creature_texture.png -> quantised to the loaded
//          filaments, painted, written as painted.3mf in print millimetres (paint.log);
//   slice  (PrusaSlicer CLI, pipeline/print/prusa_slicer.h): painted.3mf + the shipped
//          profile -> creature.gcode (slice.log),
// and the slicer's estimates go to slice.json, read back with read_slice_estimate(). A
// failure or timeout of either is the build's outcome, with a message naming the stage.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/kiosk_config.h"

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
};

// What the slicer estimated for the G-code (from its `; estimated printing time` and
// `; filament used` comments), stored with the job and used for the ticket's ready time.
struct SliceEstimate {
  double print_time_s = 0;
  double filament_g = 0, filament_mm = 0;  // all extruders together
  int tool_changes = 0;
  std::string gcode_path;  // out_dir/creature.gcode: the print job's document
};

struct BuildRequest {
  std::string command;  // path of the `creatureshop` executable
  std::string drawing, annotations, out_dir;
  double print_height_mm = 80;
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
};
const char* to_string(BuildResult::Outcome outcome);

BuildResult run_build(const BuildRequest& request);

// The filament request of a kiosk configured for a filament printer (printer.driver =
// marlin): filaments, slicer, profile and timeouts.slice_s; nullopt for other drivers.
std::optional<FilamentSliceRequest> filament_slice_request(const KioskConfig& config);
// The print document of a build folder for the configured driver: creature.gcode for a
// filament printer, creature.3mf otherwise.
std::string print_document(const KioskConfig& config, const std::string& out_dir);

// slice.json of a build folder (written by run_build after slicing); nullopt and a reason
// when it is missing or malformed.
std::optional<SliceEstimate> read_slice_estimate(const std::string& out_dir, std::string* error);

}  // namespace cs::kiosk
