// Runs `creatureshop build` (docs: shared/contracts/cli.md) in a child process in its own
// process group, so that a pipeline crash, hang or runaway allocation cannot take the
// kiosk down: the daemon only sees an outcome.
#pragma once

#include <chrono>
#include <functional>
#include <string>

namespace cs::kiosk {

struct BuildRequest {
  std::string command;  // path of the `creatureshop` executable
  std::string drawing, annotations, out_dir;
  double print_height_mm = 80;
  int threads = 2;
  std::chrono::milliseconds timeout{300000};
  std::string log_path;           // the worker's stdout and stderr
  std::function<void()> on_wait;  // called every ~50 ms while waiting (watchdog heartbeat)
};

struct BuildResult {
  enum Outcome { kBuilt, kRejected, kFailed, kCrashed, kTimedOut, kNotStarted };
  Outcome outcome = kNotStarted;
  int exit_code = -1;
  int signal = 0;
  std::string message;  // for staff and logs; never contains drawing content
};
const char* to_string(BuildResult::Outcome outcome);

BuildResult run_build(const BuildRequest& request);

}  // namespace cs::kiosk
