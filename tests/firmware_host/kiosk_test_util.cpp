#include "tests/firmware_host/kiosk_test_util.h"

#include <fcntl.h>
#include <png.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/printer_link/ipp_test_printer.h"

extern char** environ;

namespace cs::testing {

bool write_test_drawing(const std::string& path, int width, int height) {
  std::vector<png_byte> px(static_cast<std::size_t>(width) * height * 3, 250);
  for (int y = height / 3; y < 2 * height / 3; ++y)
    for (int x = width / 3; x < 2 * width / 3; ++x) {
      png_byte* p = &px[(static_cast<std::size_t>(y) * width + x) * 3];
      p[0] = 220, p[1] = 80, p[2] = 40;
    }
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(width);
  img.height = static_cast<png_uint_32>(height);
  img.format = PNG_FORMAT_RGB;
  return png_image_write_to_file(&img, path.c_str(), 0, px.data(), 0, nullptr) != 0;
}

int start_process(const std::vector<std::string>& args, const std::string& log,
                  const std::vector<std::string>& extra_env) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  for (auto& e : extra_env) env.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

RunResult run_process(const std::vector<std::string>& args, int timeout_s,
                      const std::vector<std::string>& extra_env) {
  RunResult r;
  const std::string dir = make_temp_dir("run");
  const std::string log = dir + "/out.log";
  const pid_t pid = start_process(args, log, extra_env);
  if (pid <= 0) return r;
  int status = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.output = "(killed after " + std::to_string(timeout_s) + " s)\n";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.output += read_file(log);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  remove_tree(dir);
  return r;
}

std::string kiosk_binary() { return std::string(CS_BINARY_DIR) + "/bin/creatureshop-kiosk"; }
std::string cli_binary() { return std::string(CS_BINARY_DIR) + "/bin/creatureshop"; }
std::string source_path(const std::string& rel) { return std::string(CS_SOURCE_DIR) + "/" + rel; }
void write_shell_script(const std::string& path, const std::string& body) {
  std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
}

void write_stand_in_build(const std::string& path, const std::string& extra_files) {
  std::string body =
      "while [ $# -gt 0 ]; do [ \"$1\" = --out ] && out=\"$2\"; shift; done\nmkdir -p \"$out\" && ";
  if (!extra_files.empty()) body += "cp " + extra_files + " \"$out/\" && ";
  body += "cp '" + kiosk_data("cube.3mf") +
          "' \"$out/.c.tmp\" && mv \"$out/.c.tmp\" \"$out/creature.3mf\"";
  write_shell_script(path, body);
}

std::string kiosk_data(const std::string& name) {
  return std::string(CS_SOURCE_DIR) + "/tests/data/kiosk/" + name;
}

}  // namespace cs::testing
