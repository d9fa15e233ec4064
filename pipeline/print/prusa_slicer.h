// Slicing with the PrusaSlicer command line (Debian `prusa-slicer`) in a child process: its
// own process group, setrlimit caps on address space, CPU time and output file size, and a
// wall-clock limit after which the group is killed. A failure is an outcome with a message,
// never a hang. From the G-code it reads PrusaSlicer's estimated print time and filament
// use, and counts the tool changes. Models keep their plate position (--dont-arrange): the
// print transform already centred them.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace cs {

struct SliceRequest {
  std::string executable = "prusa-slicer";
  std::string model_3mf;
  std::string profile_ini;   // printer + print + filament settings (printer_link/profiles/)
  std::string output_gcode;  // written via a temporary file and renamed
  std::string log_path;      // the slicer's stdout and stderr; empty: /dev/null
  std::chrono::milliseconds timeout{600000};
  std::uint64_t address_space_bytes = std::uint64_t(8) << 30;
  std::uint64_t max_file_bytes = std::uint64_t(1) << 30;
  int cpu_seconds = 1800;
  std::function<void()> on_wait;  // called every ~20 ms while the slicer runs (a heartbeat)
  // Slicing again after bad output (see GcodeStats::bad_coordinates), within `timeout` in all.
  int attempts = 3;
};

// What PrusaSlicer writes into its G-code, and what the streamer will send.
struct GcodeStats {
  double print_time_s = 0;          // "; estimated printing time (normal mode) = 1h 2m 3s"
  std::vector<double> filament_mm;  // "; filament used [mm] = a, b, ..." per extruder
  std::vector<double> filament_g;   // "; filament used [g] = ..."
  double total_filament_g = 0;
  int tool_changes = 0;  // T<n> selecting another tool than the current one
  std::vector<int> tools_used;
  long command_lines = 0;  // non-empty lines after stripping comments
  // G0/G1 X or Y words that are not finite numbers or lie outside [-1000, 1000] mm:
  // PrusaSlicer 2.5.0 sometimes writes "X-inf" or "X465367" on wipe tower moves (not
  // reproducible run to run), and its time estimate is then garbage too.
  long bad_coordinates = 0;
};
GcodeStats read_gcode_stats(std::string_view gcode);
// An estimate longer than this (a week) is treated as the slicer's garbage, not a print.
constexpr double kMaxPlausiblePrintSeconds = 7 * 24 * 3600;
// "1d 2h 3m 4s" and the like; negative when unreadable.
double parse_prusa_duration(std::string_view text);

struct SliceResult {
  enum Outcome { kSliced, kFailed, kTimedOut, kCrashed, kNotStarted, kBadOutput };
  Outcome outcome = kNotStarted;
  int exit_code = -1;
  int signal = 0;
  std::string message;
  GcodeStats stats;
  double wall_s = 0;
};
const char* to_string(SliceResult::Outcome outcome);

SliceResult slice_with_prusa_slicer(const SliceRequest& request);

}  // namespace cs
