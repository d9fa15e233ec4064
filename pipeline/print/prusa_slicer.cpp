#include "pipeline/print/prusa_slicer.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "pipeline/io/atomic_file.h"

namespace cs {
namespace {

std::vector<double> number_list(std::string_view s) {
  std::vector<double> out;
  std::string copy(s);
  const char* p = copy.c_str();
  while (*p) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) {
      ++p;
      continue;
    }
    out.push_back(v);
    p = end;
  }
  return out;
}

std::string_view after_equals(std::string_view line) {
  const auto eq = line.find('=');
  return eq == std::string_view::npos ? std::string_view{} : line.substr(eq + 1);
}

}  // namespace

const char* to_string(SliceResult::Outcome outcome) {
  switch (outcome) {
    case SliceResult::kSliced:
      return "sliced";
    case SliceResult::kFailed:
      return "failed";
    case SliceResult::kTimedOut:
      return "timed out";
    case SliceResult::kCrashed:
      return "crashed";
    case SliceResult::kNotStarted:
      return "not started";
    case SliceResult::kBadOutput:
      return "bad output";
  }
  return "unknown";
}

double parse_prusa_duration(std::string_view text) {
  double total = 0;
  bool any = false;
  std::size_t i = 0;
  while (i < text.size()) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) {
      ++i;
      continue;
    }
    double v = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
      v = v * 10 + (text[i++] - '0');
    if (i >= text.size()) return -1;
    switch (text[i]) {
      case 'd':
        total += v * 86400;
        break;
      case 'h':
        total += v * 3600;
        break;
      case 'm':
        total += v * 60;
        break;
      case 's':
        total += v;
        break;
      default:
        return -1;
    }
    any = true;
    ++i;
  }
  return any ? total : -1;
}

GcodeStats read_gcode_stats(std::string_view gcode) {
  GcodeStats stats;
  std::set<int> tools;
  int current = -1;
  std::size_t start = 0;
  while (start < gcode.size()) {
    std::size_t end = gcode.find('\n', start);
    if (end == std::string_view::npos) end = gcode.size();
    std::string_view line = gcode.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.front() == ';') {
      if (line.find("estimated printing time (normal mode)") != std::string_view::npos) {
        stats.print_time_s = parse_prusa_duration(after_equals(line));
      } else if (line.find("total filament used [g]") != std::string_view::npos) {
        const auto v = number_list(after_equals(line));
        if (!v.empty()) stats.total_filament_g = v.front();
      } else if (line.find("filament used [mm]") != std::string_view::npos) {
        stats.filament_mm = number_list(after_equals(line));
      } else if (line.find("filament used [g]") != std::string_view::npos) {
        stats.filament_g = number_list(after_equals(line));
      }
      continue;
    }
    const auto semicolon = line.find(';');
    if (semicolon != std::string_view::npos) line = line.substr(0, semicolon);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    if (line.empty()) continue;
    ++stats.command_lines;
    if (line.size() > 2 && line[0] == 'G' && (line[1] == '0' || line[1] == '1') &&
        (line.size() == 2 || line[2] == ' ')) {
      for (std::size_t i = 2; i < line.size(); ++i) {
        if ((line[i] != 'X' && line[i] != 'Y') || line[i - 1] != ' ') continue;
        const std::string word(line.substr(i + 1, line.find(' ', i) - (i + 1)));
        char* parsed_to = nullptr;
        const double v = std::strtod(word.c_str(), &parsed_to);
        if (word.empty() || *parsed_to || !std::isfinite(v) || std::abs(v) > 1000)
          ++stats.bad_coordinates;
      }
    }
    if (line.size() > 1 && line[0] == 'T' && std::isdigit(static_cast<unsigned char>(line[1]))) {
      const int tool = std::atoi(std::string(line.substr(1, 4)).c_str());
      if (current >= 0 && tool != current) ++stats.tool_changes;
      current = tool;
      tools.insert(tool);
    }
  }
  stats.tools_used.assign(tools.begin(), tools.end());
  if (stats.total_filament_g == 0)
    for (double g : stats.filament_g) stats.total_filament_g += g;
  return stats;
}

namespace {

SliceResult slice_once(const SliceRequest& request) {
  SliceResult result;
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(request.model_3mf, ec) ||
      !fs::is_regular_file(request.profile_ini, ec)) {
    result.message = "model or slicer profile missing";
    return result;
  }
  const fs::path target(request.output_gcode);
  const fs::path temporary = temporary_path_for(target).replace_extension(".gcode");
  const fs::path datadir = fs::path(temporary).replace_extension(".datadir");
  fs::create_directories(datadir, ec);

  const std::vector<std::string> args = {
      request.executable,  "--datadir",      datadir.string(), "--load",
      request.profile_ini, "--export-gcode", "--dont-arrange", "--output",
      temporary.string(),  request.model_3mf};
  const auto started = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.message = std::string("fork: ") + std::strerror(errno);
    return result;
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    const rlimit as{request.address_space_bytes, request.address_space_bytes};
    const rlimit cpu{static_cast<rlim_t>(request.cpu_seconds),
                     static_cast<rlim_t>(request.cpu_seconds)};
    const rlimit fsize{request.max_file_bytes, request.max_file_bytes};
    const rlimit core{0, 0};
    ::setrlimit(RLIMIT_AS, &as);
    ::setrlimit(RLIMIT_CPU, &cpu);
    ::setrlimit(RLIMIT_FSIZE, &fsize);
    ::setrlimit(RLIMIT_CORE, &core);
    const int log = ::open(request.log_path.empty() ? "/dev/null" : request.log_path.c_str(),
                           O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int null_in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (log >= 0) {
      ::dup2(log, 1);
      ::dup2(log, 2);
    }
    if (null_in >= 0) ::dup2(null_in, 0);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    _exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent, so the kill below cannot miss the group

  int status = 0;
  bool timed_out = false;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      result.message = std::string("waitpid: ") + std::strerror(errno);
      return result;
    }
    if (std::chrono::steady_clock::now() - started > request.timeout) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    if (request.on_wait) request.on_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // helpers the slicer left behind
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  fs::remove_all(datadir, ec);
  auto fail = [&](SliceResult::Outcome outcome, std::string message) {
    fs::remove(temporary, ec);
    result.outcome = outcome;
    result.message = std::move(message);
    return result;
  };
  if (timed_out)
    return fail(SliceResult::kTimedOut,
                "slicer killed after " + std::to_string(request.timeout.count() / 1000) + " s");
  if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
    return fail(SliceResult::kCrashed, std::string("slicer died of signal ") +
                                           std::to_string(result.signal) + " (" +
                                           ::strsignal(result.signal) + ")");
  }
  result.exit_code = WEXITSTATUS(status);
  if (result.exit_code == 127)
    return fail(SliceResult::kNotStarted, "cannot run " + request.executable);
  if (result.exit_code != 0)
    return fail(SliceResult::kFailed,
                "slicer exited with status " + std::to_string(result.exit_code) +
                    (request.log_path.empty() ? "" : " (see " + request.log_path + ")"));
  std::ifstream in(temporary, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) return fail(SliceResult::kBadOutput, "the slicer wrote no G-code");
  result.stats = read_gcode_stats(text.str());
  if (result.stats.command_lines == 0 || result.stats.print_time_s <= 0)
    return fail(SliceResult::kBadOutput, "the G-code has no commands or no time estimate");
  if (result.stats.bad_coordinates > 0 || result.stats.print_time_s > kMaxPlausiblePrintSeconds)
    return fail(SliceResult::kBadOutput,
                "the slicer wrote " + std::to_string(result.stats.bad_coordinates) +
                    " non-finite or out-of-range coordinates (estimate " +
                    std::to_string(static_cast<long long>(result.stats.print_time_s)) + " s)");
  if (const auto committed = commit_temporary(temporary, target); !committed)
    return fail(SliceResult::kBadOutput, committed.error().message);
  result.outcome = SliceResult::kSliced;
  return result;
}

}  // namespace

SliceResult slice_with_prusa_slicer(const SliceRequest& request) {
  // Bad output of PrusaSlicer 2.5.0 (see GcodeStats::bad_coordinates) does not repeat run to
  // run: slice again, in what is left of the time limit.
  const auto started = std::chrono::steady_clock::now();
  SliceRequest attempt = request;
  SliceResult result;
  double wall_s = 0;
  for (int i = 0; i < std::max(1, request.attempts); ++i) {
    const auto used = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - started);
    if (i > 0 && used >= request.timeout) break;
    attempt.timeout = request.timeout - (i > 0 ? used : std::chrono::milliseconds(0));
    result = slice_once(attempt);
    wall_s += result.wall_s;
    result.wall_s = wall_s;
    if (result.outcome != SliceResult::kBadOutput) break;
  }
  return result;
}

}  // namespace cs
