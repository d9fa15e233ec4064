#include "firmware_host/pipeline_worker.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

extern char** environ;

namespace cs::kiosk {

const char* to_string(BuildResult::Outcome outcome) {
  switch (outcome) {
    case BuildResult::kBuilt:
      return "built";
    case BuildResult::kRejected:
      return "rejected";
    case BuildResult::kFailed:
      return "failed";
    case BuildResult::kCrashed:
      return "crashed";
    case BuildResult::kTimedOut:
      return "timed out";
    case BuildResult::kNotStarted:
      return "not started";
  }
  return "unknown";
}

BuildResult run_build(const BuildRequest& req) {
  BuildResult result;
  std::error_code ec;
  std::filesystem::create_directories(req.out_dir, ec);
  char height[32];
  std::snprintf(height, sizeof height, "%g", req.print_height_mm);
  std::vector<std::string> args = {req.command, "build",         "--image",
                                   req.drawing, "--annotations", req.annotations,
                                   "--out",     req.out_dir,     "--print-height-mm",
                                   height,      "--threads",     std::to_string(req.threads),
                                   "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = req.log_path.empty() ? "/dev/null" : req.log_path;
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0640);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: a timeout kills the whole tree
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, req.command.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    result.message = "cannot start the pipeline: " + std::string(std::strerror(rc));
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + req.timeout;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      result.message = "lost the pipeline worker";
      return result;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      result.outcome = BuildResult::kTimedOut;
      result.message = "the build took longer than the configured timeout";
      return result;
    }
    if (req.on_wait) req.on_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-pid, SIGKILL);  // leftovers of the group, if any
  if (WIFSIGNALED(status)) {
    result.outcome = BuildResult::kCrashed;
    result.signal = WTERMSIG(status);
    result.message = std::string("the pipeline crashed (") + strsignal(result.signal) + ")";
    return result;
  }
  result.exit_code = WEXITSTATUS(status);
  if (result.exit_code == 0) {
    if (std::filesystem::exists(req.out_dir + "/creature.3mf")) {
      result.outcome = BuildResult::kBuilt;
    } else {
      result.outcome = BuildResult::kFailed;
      result.message = "the build reported success but wrote no creature.3mf";
    }
  } else if (result.exit_code == 2) {
    result.outcome = BuildResult::kRejected;
    result.message = "the drawing or annotations were rejected";
  } else {
    result.outcome = BuildResult::kFailed;
    result.message = "the build failed (exit " + std::to_string(result.exit_code) + ")";
  }
  return result;
}

}  // namespace cs::kiosk
