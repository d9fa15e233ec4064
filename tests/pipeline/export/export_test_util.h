// Shared helpers for the exporter tests.
#pragma once

#include <unistd.h>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/export/print_transform.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

namespace cs::testing {

// A drawing-frame test mesh stood on the drawing's up in the printer frame (mm), `height_mm`
// tall: what make_printable hands the exporters for a solid that needs no fixing.
inline TexturedMesh in_print_frame(const TexturedMesh& m, double height_mm) {
  TexturedMesh out = m;
  out.mesh.V = print_transform(m.mesh.V, {height_mm, {125.0, 105.0}}).apply(m.mesh.V);
  return out;
}

// A fresh, empty folder under the build tree, named for the test.
inline std::filesystem::path fresh_output_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(CS_BINARY_DIR) / "test_outputs" /
                                    "export" / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline int count_files(const std::filesystem::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

// Runs a shell command, returning its standard output and error together, and its status.
struct CommandResult {
  std::string output;
  int status = -1;
};
inline CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  r.status = ::pclose(pipe);
  return r;
}

// `prusa-slicer --info FILE` (no display needed for --info).
inline std::string prusa_slicer_info(const std::filesystem::path& file) {
  return run_command("env -u DISPLAY -u WAYLAND_DISPLAY '" + std::string(CS_PRUSA_SLICER) +
                     "' --info '" + file.string() + "'")
      .output;
}

// A number from `--info` output ("size_z = 80.000000"); -1 when the key is missing.
inline double prusa_info_value(const std::string& info, const std::string& key) {
  std::smatch match;
  if (!std::regex_search(info, match, std::regex(key + R"( = ([-0-9.]+))"))) return -1;
  return std::stod(match[1]);
}

// The Khronos glTF validator's one-line JSON summary of FILE (scripts/validate-gltf), installing
// the pinned validator first if needed.
inline CommandResult validate_gltf(const std::filesystem::path& file) {
  const std::filesystem::path tool =
      std::filesystem::path(CS_SOURCE_DIR) / "scripts" / "validate-gltf";
  const CommandResult install = run_command("'" + (tool / "install.sh").string() + "'");
  if (install.status != 0) return install;
  return run_command("'" + std::string(CS_NODE) + "' '" + (tool / "validate.mjs").string() + "' '" +
                     file.string() + "'");
}

}  // namespace cs::testing
