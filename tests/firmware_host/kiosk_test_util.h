// Helpers for the kiosk tests: a synthetic drawing, and running the daemon binary.
#pragma once

#include <string>
#include <vector>

namespace cs::testing {

// A white sheet with a coloured blob: what the file camera hands to the kiosk.
bool write_test_drawing(const std::string& path, int width, int height);

struct RunResult {
  int exit_code = -1;
  int signal = 0;
  std::string output;  // stdout + stderr
};
// Runs `args` (args[0] an absolute path) with a time limit; output captured.
RunResult run_process(const std::vector<std::string>& args, int timeout_s,
                      const std::vector<std::string>& extra_env = {});
// Starts it in the background (output to `log`); returns its pid.
int start_process(const std::vector<std::string>& args, const std::string& log,
                  const std::vector<std::string>& extra_env = {});

// An executable /bin/sh script at `path` with `body` after the #! line.
void write_shell_script(const std::string& path, const std::string& body);
// A stand-in `creatureshop build` at `path`: it finds --out and writes the test cube there as
// creature.3mf (atomically, by a rename), after copying `extra_files` (a shell glob) into --out
// if given. The daemon tests need a model in milliseconds, not a real build.
void write_stand_in_build(const std::string& path, const std::string& extra_files = "");

std::string kiosk_binary();                       // CS_BINARY_DIR/bin/creatureshop-kiosk
std::string cli_binary();                         // CS_BINARY_DIR/bin/creatureshop
std::string source_path(const std::string& rel);  // CS_SOURCE_DIR/REL
std::string kiosk_data(const std::string& name);  // CS_SOURCE_DIR/tests/data/kiosk/NAME

}  // namespace cs::testing
