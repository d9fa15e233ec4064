#include "firmware_host/pipeline_worker.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "firmware_host/session_store.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/print/filament_preview.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_3mf_writer.h"
#include "pipeline/print/mmu_painting.h"
#include "pipeline/print/prusa_slicer.h"

extern char** environ;

namespace cs::kiosk {
namespace {

namespace fs = std::filesystem;

enum class Waited { kExited, kTimedOut, kLost };

// Waits for `pid` (leader of its own process group) until `timeout`; on timeout the whole
// group is killed. Leftovers of the group are killed in any case.
Waited wait_for_child(pid_t pid, std::chrono::milliseconds timeout,
                      const std::function<void()>& on_wait, int* status) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const pid_t done = ::waitpid(pid, status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return Waited::kLost;
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, status, 0);
      return Waited::kTimedOut;
    }
    if (on_wait) on_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-pid, SIGKILL);  // leftovers of the group, if any
  return Waited::kExited;
}

// The last non-empty line of a log, for the job's message.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Exit codes of the paint child. kPreviewFailed: painted.3mf is written, the preview is not.
constexpr int kPainted = 0, kBadModel = 3, kQuantisationRefused = 4, kWriteFailed = 5,
              kOutOfMemory = 6, kPreviewFailed = 8;

// The helper that renders the preview (filament_preview_main.cpp): the configured path, or
// creatureshop-filament-preview beside the running executable (/usr/bin, build/bin).
std::string preview_command(const FilamentSliceRequest& fr) {
  if (!fr.preview_command.empty()) return fr.preview_command;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path("/usr/bin") : self.parent_path()) / "creatureshop-filament-preview";
}

constexpr const char* kHelperSaidWhy = "(the helper's reason is in paint.log)";

// In the paint child: runs the preview helper (same process group, inherits the rlimits) with
// the painting on its stdin and its output into paint.log. "" when it wrote the preview;
// otherwise why not (the helper's own reason is then already the last line of paint.log).
std::string run_preview_helper(const BuildRequest& req, const std::vector<Filament>& filaments,
                               const FilamentQuantisation& quantised, const MmuPainting& painting,
                               std::FILE* log) {
  std::vector<double> area(filaments.size(), 0.0);
  for (const FilamentRegion& r : quantised.regions)
    if (r.filament >= 0 && r.filament < static_cast<int>(area.size()))
      area[r.filament] += r.area_mm2;
  nlohmann::json in = {{"out_dir", req.out_dir},
                       {"panel_px", req.filament->preview_panel_px},
                       {"codes", painting.face_code}};
  in["filaments"] = nlohmann::json::array();
  for (std::size_t k = 0; k < filaments.size(); ++k) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%02x%02x%02x", filaments[k].srgb[0], filaments[k].srgb[1],
                  filaments[k].srgb[2]);
    in["filaments"].push_back({{"name", filaments[k].name}, {"srgb", hex}, {"area_mm2", area[k]}});
  }
  const std::string text = in.dump();

  const std::string command = preview_command(*req.filament);
  int stdin_pipe[2];
  if (::pipe2(stdin_pipe, O_CLOEXEC) != 0) return std::string("pipe: ") + std::strerror(errno);
  std::fflush(log);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, stdin_pipe[0], 0);
  posix_spawn_file_actions_adddup2(&actions, ::fileno(log), 1);
  posix_spawn_file_actions_adddup2(&actions, ::fileno(log), 2);
  // Signals as for the build: none blocked, default dispositions (the daemon's are its own).
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  std::string arg0 = command;
  char* argv[] = {arg0.data(), nullptr};
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, command.c_str(), &actions, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(stdin_pipe[0]);
  if (rc != 0) {
    ::close(stdin_pipe[1]);
    return "cannot start " + command + ": " + std::strerror(rc);
  }
  ::signal(SIGPIPE, SIG_IGN);  // a helper that dies early must not take the child with it
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(stdin_pipe[1], text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(stdin_pipe[1]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  if (WIFEXITED(status) && WEXITSTATUS(status) == 1) return kHelperSaidWhy;
  if (WIFSIGNALED(status))
    return std::string("the preview process crashed (") + strsignal(WTERMSIG(status)) + ")";
  return "the preview process ended with status " + std::to_string(status);
}

// The printable toy of a build folder (creature_print.obj + creature_print_texture.png), checked
// to be in printer millimetres on the plate; nullopt and why not.
std::optional<TexturedMesh> read_printable_toy(const std::string& out_dir, std::string* why) {
  PipelineExpected<TexturedMesh> obj = read_textured_obj(out_dir + "/creature_print.obj");
  if (!obj) return *why = "cannot read creature_print.obj: " + obj.error().message, std::nullopt;
  const Eigen::MatrixX3d& V = obj->mesh.V;
  // cli.md: the lowest point on z = 0; no taller than print.height_mm can be (300 mm).
  const double z_min = V.col(2).minCoeff(), z_max = V.col(2).maxCoeff();
  if (!V.allFinite() || std::abs(z_min) > 0.5 || z_max <= 0 || z_max > 300) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "creature_print.obj is not a toy on the plate (z from %.1f to %.1f mm)", z_min,
                  z_max);
    return *why = line, std::nullopt;
  }
  if (obj->texture.empty())
    return *why = "creature_print.obj has no texture coordinates or creature_print_texture.png",
           std::nullopt;
  return std::move(*obj);
}

// The paint stage, run in the forked child: painted.3mf (then `painted` is called), then the
// filament preview. Exit codes above.
int paint_model(const BuildRequest& req, std::FILE* log, const std::function<void()>& painted) {
  auto say = [&](const std::string& line) {
    std::fprintf(log, "%s\n", line.c_str());
    std::fflush(log);
  };
  const auto start = std::chrono::steady_clock::now();
  const FilamentSliceRequest& fr = *req.filament;
  // The printable toy as built: printer millimetres, z up, on the plate; used as it is.
  std::string why;
  const std::optional<TexturedMesh> toy = read_printable_toy(req.out_dir, &why);
  if (!toy) return say(why), kBadModel;
  const TexturedMesh& mesh = *toy;
  std::vector<Filament> filaments;
  for (const FilamentColour& f : fr.filaments) filaments.push_back({f.name, f.srgb});
  FilamentQuantisationOptions q;
  q.mm_per_unit = 1.0;
  q.min_region_area_mm2 = fr.min_region_area_mm2;
  q.min_region_width_mm = fr.min_region_width_mm;
  const FilamentQuantisation quantised = quantise_to_filaments(mesh, filaments, q);
  if (!quantised.error.empty())
    return say("quantisation: " + quantised.error), kQuantisationRefused;
  MmuPaintingOptions p;
  p.mm_per_unit = 1.0;
  const MmuPainting painting = paint_filaments(mesh, filaments, quantised, p);
  const std::string error =
      write_mmu_3mf(req.out_dir + "/painted.3mf", mesh.mesh, painting.face_code);
  if (!error.empty()) return say("painted 3MF: " + error), kWriteFailed;
  for (const FilamentRegion& r : quantised.regions) {
    char line[160];
    std::snprintf(line, sizeof line, "region T%d: %d faces, %.1f mm2, Delta E %.1f", r.filament,
                  r.faces, r.area_mm2, r.delta_e);
    say(line);
  }
  const double paint_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  char line[200];
  std::snprintf(line, sizeof line, "painted %d faces, %d split, %zu regions in %.0f ms",
                mesh.num_faces(), painting.split_faces, quantised.regions.size(), paint_ms);
  say(line);
  painted();
  if (!fr.render_preview) return kPainted;
  // The preview shows the printable toy as the kiosk's screen does (cs::print_to_view_frame).
  const std::string preview_error = run_preview_helper(req, filaments, quantised, painting, log);
  if (preview_error == kHelperSaidWhy) return kPreviewFailed;
  if (!preview_error.empty())
    return say("filament preview not rendered: " + preview_error), kPreviewFailed;
  return kPainted;
}

// Forks the paint stage into its own process group with rlimits; fills `result` on failure.
// The child reports on a pipe when painted.3mf is written: from then on the preview has its
// own time limit, and whatever happens to it (an error, a crash, a hang in the GL driver) is a
// warning, and the build goes on to the slicer.
bool run_paint_stage(const BuildRequest& req, BuildResult* result) {
  const std::string log_path = req.out_dir + "/paint.log";
  std::FILE* log = std::fopen(log_path.c_str(), "we");  // not inherited by the preview helper
  if (!log) {
    result->outcome = BuildResult::kFailed;
    result->message = "cannot write " + log_path;
    return false;
  }
  const FilamentSliceRequest& fr = *req.filament;
  int painted_pipe[2];
  if (::pipe2(painted_pipe, O_CLOEXEC) != 0) {
    std::fclose(log);
    result->outcome = BuildResult::kNotStarted;
    result->message = std::string("cannot start the paint stage: ") + std::strerror(errno);
    return false;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::close(painted_pipe[0]);
    const rlim_t as = fr.paint_address_space_bytes;
    // The paint child's own CPU over the paint and preview limits; the preview helper is a new
    // process with a CPU count of its own, bounded by the parent's preview deadline.
    const rlim_t cpu = static_cast<rlim_t>(
        (fr.paint_timeout.count() + (fr.render_preview ? fr.preview_timeout.count() : 0)) / 1000 +
        1);
    const rlimit as_limit{as, as}, cpu_limit{cpu, cpu}, no_core{0, 0};
    ::setrlimit(RLIMIT_AS, &as_limit);
    ::setrlimit(RLIMIT_CPU, &cpu_limit);
    ::setrlimit(RLIMIT_CORE, &no_core);
    bool painted = false;
    int code = kOutOfMemory;
    try {
      cv::setNumThreads(0);  // the parent's thread pool did not survive the fork
      code = paint_model(req, log, [&] {
        painted = true;
        const char byte = 'p';
        while (::write(painted_pipe[1], &byte, 1) < 0 && errno == EINTR) {
        }
      });
    } catch (const std::bad_alloc&) {
      std::fprintf(log, "%sout of memory (address space limit)\n",
                   painted ? "filament preview not rendered: " : "");
      if (painted) code = kPreviewFailed;
    } catch (const std::exception& e) {
      std::fprintf(log, "%s%s\n",
                   painted ? "filament preview not rendered: " : "paint failed: ", e.what());
      code = painted ? kPreviewFailed : kWriteFailed;
    }
    std::fflush(log);
    ::_exit(code);
  }
  std::fclose(log);
  ::close(painted_pipe[1]);
  if (pid < 0) {
    ::close(painted_pipe[0]);
    result->outcome = BuildResult::kNotStarted;
    result->message = std::string("cannot start the paint stage: ") + std::strerror(errno);
    return false;
  }
  ::setpgid(pid, pid);
  ::fcntl(painted_pipe[0], F_SETFL, O_NONBLOCK);
  bool painted = false;
  auto check_painted = [&] {
    char byte = 0;
    if (!painted && ::read(painted_pipe[0], &byte, 1) == 1) painted = true;
    return painted;
  };
  const auto paint_deadline = std::chrono::steady_clock::now() + fr.paint_timeout;
  auto preview_deadline = paint_deadline;
  int status = 0;
  Waited waited = Waited::kExited;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      waited = Waited::kLost;
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!painted && check_painted()) preview_deadline = now + fr.preview_timeout;
    if (now >= (painted ? preview_deadline : paint_deadline)) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      waited = Waited::kTimedOut;
      break;
    }
    if (req.on_wait) req.on_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-pid, SIGKILL);  // leftovers of the group, if any
  check_painted();
  ::close(painted_pipe[0]);
  // kPreviewFailed is only returned after painted.3mf is written, whether or not the byte came.
  if (waited == Waited::kExited && WIFEXITED(status) && WEXITSTATUS(status) == kPreviewFailed)
    painted = true;
  if (waited == Waited::kExited && WIFEXITED(status) && WEXITSTATUS(status) == kPainted)
    return true;
  if (painted) {
    // The painting is done; only the preview is missing. Say why, in paint.log too when the
    // child could not.
    std::string why;
    if (waited == Waited::kExited && WIFEXITED(status) && WEXITSTATUS(status) == kPreviewFailed) {
      why = last_line(log_path);
    } else {
      why = waited == Waited::kTimedOut
                ? "filament preview not rendered: killed after " +
                      std::to_string(fr.preview_timeout.count() / 1000) + " s"
            : waited == Waited::kExited && WIFSIGNALED(status)
                ? std::string("filament preview not rendered: the paint child crashed (") +
                      strsignal(WTERMSIG(status)) + ")"
                : "filament preview not rendered: the paint child ended with status " +
                      std::to_string(status);
      if (std::FILE* append = std::fopen(log_path.c_str(), "a")) {
        std::fprintf(append, "%s\n", why.c_str());
        std::fclose(append);
      }
    }
    // A half-written image never stays behind (a killed child leaves its temporary file).
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(req.out_dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(".filament_preview.", 0) == 0) fs::remove(entry.path(), ec);
    }
    fs::remove(req.out_dir + "/filament_preview.png", ec);
    fs::remove(req.out_dir + "/filament_preview.json", ec);
    result->warnings.push_back(why);
    return true;
  }
  result->stage = "paint";
  if (waited == Waited::kTimedOut) {
    result->outcome = BuildResult::kTimedOut;
    result->message = "painting the filaments took longer than " +
                      std::to_string(fr.paint_timeout.count() / 1000) + " s";
  } else if (waited == Waited::kExited && WIFSIGNALED(status)) {
    result->outcome = BuildResult::kCrashed;
    result->signal = WTERMSIG(status);
    result->message =
        std::string("painting the filaments crashed (") + strsignal(result->signal) + ")";
  } else {
    result->outcome = BuildResult::kFailed;
    result->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result->message = "painting the filaments failed: " + last_line(log_path);
  }
  return false;
}

bool run_slice_stage(const BuildRequest& req, BuildResult* result) {
  const FilamentSliceRequest& fr = *req.filament;
  SliceRequest slice;
  slice.executable = fr.slicer;
  slice.model_3mf = req.out_dir + "/painted.3mf";
  slice.profile_ini = fr.profile_ini;
  slice.output_gcode = req.out_dir + "/creature.gcode";
  slice.log_path = req.out_dir + "/slice.log";
  slice.timeout = fr.slice_timeout;
  slice.on_wait = req.on_wait;
  const SliceResult sliced = slice_with_prusa_slicer(slice);
  if (sliced.outcome != SliceResult::kSliced) {
    result->stage = "slice";
    result->outcome = sliced.outcome == SliceResult::kTimedOut     ? BuildResult::kTimedOut
                      : sliced.outcome == SliceResult::kCrashed    ? BuildResult::kCrashed
                      : sliced.outcome == SliceResult::kNotStarted ? BuildResult::kNotStarted
                                                                   : BuildResult::kFailed;
    result->exit_code = sliced.exit_code;
    result->signal = sliced.signal;
    result->message = std::string("slicing ") + to_string(sliced.outcome) + ": " + sliced.message;
    return false;
  }
  SliceEstimate estimate;
  estimate.print_time_s = sliced.stats.print_time_s;
  estimate.tool_changes = sliced.stats.tool_changes;
  for (double g : sliced.stats.filament_g) estimate.filament_g += g;
  if (sliced.stats.total_filament_g > 0) estimate.filament_g = sliced.stats.total_filament_g;
  for (double mm : sliced.stats.filament_mm) estimate.filament_mm += mm;
  estimate.gcode_path = slice.output_gcode;
  const nlohmann::json j = {{"format", "creatureshop.slice"},
                            {"version", 1},
                            {"gcode", "creature.gcode"},
                            {"estimated_print_s", estimate.print_time_s},
                            {"filament_g", estimate.filament_g},
                            {"filament_mm", estimate.filament_mm},
                            {"tool_changes", estimate.tool_changes},
                            {"slice_wall_s", sliced.wall_s}};
  std::string error;
  if (!write_file_atomic(req.out_dir + "/slice.json", j.dump(2) + "\n", &error)) {
    result->stage = "slice";
    result->outcome = BuildResult::kFailed;
    result->message = "cannot record the slicer's estimates: " + error;
    return false;
  }
  result->slice = estimate;
  return true;
}

}  // namespace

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

std::vector<std::string> build_arguments(const BuildRequest& req) {
  char height[32];
  std::snprintf(height, sizeof height, "%g", req.print_height_mm);
  std::vector<std::string> args = {req.command, "build",         "--image",
                                   req.drawing, "--annotations", req.annotations,
                                   "--out",     req.out_dir,     "--print-height-mm",
                                   height,      "--printer",     cs::to_string(req.print.printer)};
  // The ICC step is for full-colour printers; FDM keeps the filament matching.
  if (printer_rules(req.print.printer).full_colour) {
    if (!req.print.icc_profile.empty())
      args.insert(args.end(), {"--icc-profile", req.print.icc_profile});
    if (req.print.colour_boost) {
      char boost[32];
      std::snprintf(boost, sizeof boost, "%g", *req.print.colour_boost);
      args.insert(args.end(), {"--colour-boost", boost});
    }
  }
  args.insert(args.end(), {"--threads", std::to_string(req.threads), "--quiet"});
  return args;
}

BuildResult run_build(const BuildRequest& req) {
  BuildResult result;
  std::error_code ec;
  std::filesystem::create_directories(req.out_dir, ec);
  std::vector<std::string> args = build_arguments(req);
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
  result.stage = "build";
  int status = 0;
  const Waited waited = wait_for_child(pid, req.timeout, req.on_wait, &status);
  if (waited == Waited::kLost) {
    result.message = "lost the pipeline worker";
    return result;
  }
  if (waited == Waited::kTimedOut) {
    result.outcome = BuildResult::kTimedOut;
    result.message = "the build took longer than the configured timeout";
    return result;
  }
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
      if (req.filament) {
        // A re-slice never streams an older G-code.
        for (const char* stale : {"/painted.3mf", "/creature.gcode", "/slice.json",
                                  "/filament_preview.png", "/filament_preview.json"})
          fs::remove(req.out_dir + stale, ec);
        if (run_paint_stage(req, &result)) run_slice_stage(req, &result);
      }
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
