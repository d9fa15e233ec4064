// creatureshop-kiosk: the kiosk host daemon. Under systemd (Type=notify) it reports READY=1,
// STATUS= and WATCHDOG=1 (at half of WatchdogSec, only while its main loop is alive).
//
//   creatureshop-kiosk [--config FILE] [--state-dir DIR] [--touch-script FILE]
//   creatureshop-kiosk --simulate [--photos DIR | --drawing D.png] [--annotations A.json]
//                      [--touch-script FILE] [--sessions N] [--printer-peer HOST:PORT]
//                      [--wait-print SECONDS] [--report FILE]
//   creatureshop-kiosk --staff-list | --staff-cancel ID | --staff-reprint ID | --staff-approve ID
//   creatureshop-kiosk --hash-pin PIN
#include <dirent.h>
#include <signal.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "firmware_host/annotate_input.h"
#include "firmware_host/kiosk.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/kiosk_deps.h"
#include "firmware_host/touch_ui_options.h"
#include "printer_link/job_queue.h"
#include "printer_link/print_spooler.h"
#include "printer_link/usb_backend.h"
#include "session/touch_script.h"
#include "touch_ui/gl/touch_ui.h"

using namespace cs::kiosk;

namespace {

int open_fds() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/fd")) {
    while (readdir(d)) ++n;
    closedir(d);
  }
  return n - 3;  // ".", ".." and the DIR's own descriptor
}

long rss_kib() {
  long pages_total = 0, pages_resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) pages_resident = 0;
    std::fclose(f);
  }
  return pages_resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// Sends WATCHDOG=1 every half interval while the main loop's heartbeat is fresh: a hung
// kiosk stops pinging and systemd restarts it.
class Watchdog {
 public:
  explicit Watchdog(const Kiosk& kiosk) : kiosk_(kiosk) {
    uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return;
    interval_ = std::chrono::microseconds(usec);
    thread_ = std::thread([this] { run(); });
  }
  ~Watchdog() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  bool enabled() const { return interval_.count() > 0; }

 private:
  void run() {
    const auto half = interval_ / 2;
    while (!stop_) {
      const auto age = std::chrono::steady_clock::now() - kiosk_.last_heartbeat();
      if (age < interval_) sd_notify(0, "WATCHDOG=1");
      for (auto slept = std::chrono::microseconds(0); slept < half && !stop_;
           slept += std::chrono::milliseconds(20))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const Kiosk& kiosk_;
  std::chrono::microseconds interval_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

void usage() {
  std::fprintf(stderr,
               "usage: creatureshop-kiosk [--config FILE] [--state-dir DIR]"
               " [--touch-script FILE]\n"
               "       creatureshop-kiosk --simulate [--photos DIR | --drawing D.png]"
               " [--annotations A.json]\n"
               "           [--touch-script FILE] [--sessions N] [--printer-peer HOST:PORT]\n"
               "           [--wait-print SECONDS] [--report FILE]\n"
               "       creatureshop-kiosk --staff-list | --staff-cancel ID [--wait SECONDS] |"
               " --staff-reprint ID | --staff-approve ID\n"
               "       creatureshop-kiosk --hash-pin PIN\n");
}

int staff_command(const KioskConfig& config, const std::string& command, int64_t id, int wait_s) {
  auto opened = cs::printer::JobQueue::open(config.state_dir + "/jobs.sqlite");
  if (!opened) {
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", opened.error().message.c_str());
    return 1;
  }
  const std::unique_ptr<cs::printer::JobQueue>& queue = *opened;
  if (command == "list") {
    for (const auto& j : queue->list()) {
      std::printf("%lld\t%s\t%s\t%s", static_cast<long long>(j.id), j.claim_code.c_str(),
                  cs::printer::to_string(j.state), j.message.c_str());
      if (j.reprint_of) std::printf(" (reprint of %lld)", static_cast<long long>(j.reprint_of));
      if (j.cancel_requested && !cs::printer::job_state_final(j.state))
        std::printf(" (cancel requested)");
      std::printf("\n");
    }
    return 0;
  }
  // The job id printed on success: the new job's for a reprint, else the job's own.
  cs::Expected<int64_t, cs::printer::QueueError> r = int64_t{0};
  auto same_id = [id](cs::Expected<void, cs::printer::QueueError> done) {
    return done ? cs::Expected<int64_t, cs::printer::QueueError>(id) : cs::Unexpected(done.error());
  };
  if (command == "reprint") r = queue->reprint(id);
  if (command == "approve") r = same_id(queue->approve(id));
  if (command == "cancel") {
    // Queued and interrupted jobs are cancelled here. A job at the printer is held by the
    // running kiosk: the request is recorded in the queue and the kiosk carries it out
    // (cancels the USB transfers of a send in progress, or Cancel-Job at the printer).
    r = same_id(queue->request_cancel(id));
    auto job = queue->get(id);
    if (r && job && job->state != cs::printer::JobState::kCancelled) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(wait_s);
      while (std::chrono::steady_clock::now() < end && !cs::printer::job_state_final(job->state)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        job = queue->get(id);
      }
      if (job->state != cs::printer::JobState::kCancelled) {
        std::fprintf(stderr,
                     "creatureshop-kiosk: job %lld: cancel requested; it is %s (%s). The kiosk "
                     "cancels it at the printer when it runs.\n",
                     static_cast<long long>(id), cs::printer::to_string(job->state),
                     job->message.c_str());
        return cs::printer::job_state_final(job->state) ? 1 : 3;
      }
    }
  }
  if (!r) {
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", r.error().message.c_str());
    return 1;
  }
  std::printf("%lld\n", static_cast<long long>(*r));
  return 0;
}

// Replayed when --simulate has no --touch-script: one child's happy path, as screen actions
// so that it holds for any screen size.
constexpr const char* kDefaultTouchScript = R"(
0    press  touch
0    wait   capture
50   press  shutter
50   wait   annotate
100  press  make_it
100  wait   preview
150  press  print
150  wait   ticket
200  press  done
)";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using Options = std::map<std::string, std::string>;

// argv into flags; nullopt on a malformed command line.
std::optional<Options> parse_arguments(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--simulate" || a == "--staff-list" || a == "--help") {
      opt.insert_or_assign(a, std::string(1, '1'));
    } else if (a.rfind("--", 0) == 0 && i + 1 < argc) {
      opt[a] = argv[++i];
    } else {
      return std::nullopt;
    }
  }
  return opt;
}

// The `creatureshop` CLI beside this executable (a build tree's bin/, /usr/bin), if it is there.
std::string pipeline_beside_self() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path beside = self.parent_path() / "creatureshop";
  if (!ec && ::access(beside.c_str(), X_OK) == 0) return beside.string();
  return "/usr/bin/creatureshop";
}

// The configuration file, then the environment and the flags over it.
KioskConfig load_config(Options& opt) {
  KioskConfig config;
  const std::string config_path =
      opt.count("--config") ? opt["--config"] : "/etc/creatureshop/kiosk.conf";
  for (const auto& problem : load_kiosk_config(config_path, &config))
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", problem.c_str());
  if (const char* sd_state = std::getenv("STATE_DIRECTORY")) config.state_dir = sd_state;
  if (opt.count("--state-dir")) config.state_dir = opt["--state-dir"];
  if (opt.count("--photos")) {  // the file camera on a folder of photos
    config.camera_backend = "file";
    config.camera_device = opt["--photos"];
  }
  if (opt.count("--printer-peer")) {
    config.printer_backend = "fake";
    config.printer_fake_options = opt["--printer-peer"];
  }
  if (config.pipeline_command.empty()) config.pipeline_command = pipeline_beside_self();
  return config;
}

// --staff-*: one command on the queue of a kiosk that may be running; -1 when none was given.
int run_staff_flags(const KioskConfig& config, Options& opt) {
  for (const char* cmd : {"cancel", "reprint", "approve"}) {
    std::string flag = "--staff-";
    flag += cmd;
    if (opt.count(flag))
      return staff_command(config, cmd, std::atoll(opt[flag].c_str()),
                           opt.count("--wait") ? std::atoi(opt["--wait"].c_str()) : 30);
  }
  if (opt.count("--staff-list")) return staff_command(config, "list", 0, 0);
  return -1;
}

// A touch script file's events; nullopt (and a message on stderr) when it cannot be used.
std::optional<std::vector<TouchEvent>> read_touch_script(const std::string& path,
                                                         const std::string& fallback_text) {
  std::string text = fallback_text, error;
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) {
      std::fprintf(stderr, "creatureshop-kiosk: %s: cannot read the touch script\n", path.c_str());
      return std::nullopt;
    }
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto events = parse_touch_script(text, path.empty() ? "(built-in touch script)" : path);
  if (!events) {
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", events.error().message.c_str());
    return std::nullopt;
  }
  return std::move(*events);
}

// Hourly purge of expired sessions and the systemd status line.
class Housekeeping {
 public:
  explicit Housekeeping(Kiosk& kiosk) : kiosk_(kiosk) {}
  void operator()() {
    if (std::chrono::steady_clock::now() - last_purge_ > std::chrono::hours(1)) {
      kiosk_.purge_expired();
      last_purge_ = std::chrono::steady_clock::now();
    }
    sd_notifyf(0, "STATUS=%s", kiosk_.status_line().c_str());
  }

 private:
  Kiosk& kiosk_;
  std::chrono::steady_clock::time_point last_purge_{};
};

// ui.backend = touch: sessions on the touch UI until SIGTERM or until its input ends. Returns 2
// for an unreadable --touch-script, else 0 (a UI that does not start is not fatal).
int serve_touch_ui(Kiosk& kiosk, const KioskConfig& config, Options& opt,
                   Housekeeping& housekeeping) {
  cs::touch_ui::TouchUiOptions ui_options =
      touch_ui_options(config, config.ui_display, config.ui_input);
  if (opt.count("--touch-script")) {  // ui.input = script: the fingers of a touch script
    auto events = read_touch_script(opt["--touch-script"], "");
    if (!events) return 2;
    ui_options.input_options.script = std::move(*events);
    ui_options.input_options.script_name = opt["--touch-script"];
  }
  auto ui = cs::touch_ui::make_touch_ui(std::move(ui_options));
  if (!ui) {
    std::fprintf(stderr,
                 "creatureshop-kiosk: the touch UI (display %s, input %s) did not start: %s; "
                 "serving the print queue only\n",
                 config.ui_display.c_str(), config.ui_input.c_str(), ui.error().message.c_str());
    sd_notifyf(0, "STATUS=no touch UI: %s", ui.error().message.c_str());
    return 0;
  }
  std::fprintf(stderr, "creatureshop-kiosk: touch UI up (display %s, input %s)\n",
               config.ui_display.c_str(), config.ui_input.c_str());
  while (!g_stop) {
    housekeeping();
    // Returns at the end of each session; without a session only when the UI ends.
    const SessionOutcome out = kiosk.run_session(**ui, {});
    if (out.started)
      std::fprintf(stderr, "creatureshop-kiosk: session %s claim %s job %lld ended on %s\n",
                   out.session_id.c_str(), out.claim_code.c_str(),
                   static_cast<long long>(out.job_id), to_string(out.final_state));
    else if (!g_stop)
      break;
  }
  if (!g_stop) {
    const auto* touch = dynamic_cast<const cs::touch_ui::TouchUi*>(ui->get());
    const std::string why = touch ? touch->input_error() : "";
    std::fprintf(stderr,
                 "creatureshop-kiosk: the touch UI's input ended%s%s; serving the print "
                 "queue only\n",
                 why.empty() ? "" : ": ", why.c_str());
  }
  return 0;
}

// The daemon: the touch UI when configured, then (without a UI: it did not start, it ended, or
// ui.backend = script) the print queue, restored sessions, the camera and the purge.
int serve(Kiosk& kiosk, const KioskConfig& config, Options& opt) {
  kiosk.open_camera();
  Housekeeping housekeeping(kiosk);
  if (config.ui_backend == "touch") {
    if (const int rc = serve_touch_ui(kiosk, config, opt, housekeeping); rc != 0) {
      kiosk.stop();
      return rc;
    }
  } else {
    std::fprintf(stderr,
                 "creatureshop-kiosk: ui.backend = %s: sessions run with --simulate; serving "
                 "the print queue\n",
                 config.ui_backend.c_str());
  }
  while (!g_stop) {
    kiosk.heartbeat();
    housekeeping();
    for (int i = 0; i < 10 && !g_stop; ++i) {
      kiosk.heartbeat();  // well inside any WatchdogSec: a hung loop stops the pings
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  sd_notify(0, "STOPPING=1");
  kiosk.stop();
  return 0;
}

// One simulated session's line in the --report file (and on stderr).
nlohmann::json session_report(Kiosk& kiosk, const ScriptedUi& ui, const SessionOutcome& out,
                              int wait_s, bool* printed) {
  std::string state = "none";
  *printed = false;
  if (out.queued && kiosk.wait_until_idle(std::chrono::seconds(wait_s))) {
    auto job = kiosk.job(out.job_id);
    *printed = job && job->state == cs::printer::JobState::kDone;
    if (job) state = cs::printer::to_string(job->state);
  } else if (out.queued) {
    if (auto job = kiosk.job(out.job_id)) state = cs::printer::to_string(job->state);
  }
  nlohmann::json shown = nlohmann::json::array();
  for (SessionState st : ui.shown()) shown.push_back(to_string(st));
  std::fprintf(stderr, "creatureshop-kiosk: session %s claim %s job %lld: %s%s%s\n",
               out.session_id.c_str(), out.claim_code.c_str(), static_cast<long long>(out.job_id),
               state.c_str(), out.message.empty() ? "" : " - ", out.message.c_str());
  if (!ui.error().empty())
    std::fprintf(stderr, "creatureshop-kiosk: touch script: %s\n", ui.error().c_str());
  return {{"session", out.session_id},
          {"claim_code", out.claim_code},
          {"job_id", out.job_id},
          {"job_state", state},
          {"message", out.message},
          {"screens", shown},
          {"script_error", ui.error()},
          {"messages", ui.messages()},
          {"viewfinder_frames", ui.viewfinder_frames()},
          {"rss_kib", rss_kib()},
          {"open_fds", open_fds()}};
}

// --simulate: sessions replayed from a touch script; 0 when every one printed.
int simulate(Kiosk& kiosk, const KioskConfig& config, Options& opt) {
  // Without --drawing the still comes from the camera (camera.backend, or --photos) through
  // the capture pipeline; a missing camera keeps the kiosk on attract.
  if (!opt.count("--drawing")) kiosk.open_camera();
  auto events = read_touch_script(opt.count("--touch-script") ? opt["--touch-script"] : "",
                                  kDefaultTouchScript);
  if (!events) return 2;
  ScriptedUi::Options ui_options;
  ui_options.screen_width = config.screen_width_px;
  ui_options.screen_height = config.screen_height_px;
  // Longer than the kiosk's own idle timeout, so a session the child walked away from ends
  // on the kiosk's terms (back to attract) before the script gives up on it.
  ui_options.wait_timeout = std::chrono::seconds(2 * config.idle_timeout_s);
  const std::string script_name =
      opt.count("--touch-script") ? opt["--touch-script"] : "(built-in touch script)";
  ScriptedUi ui(std::move(*events), script_name, ui_options);
  // The script's fingers on the annotate screen go through the touch UI's controller.
  ui.set_annotate_input(make_controller_annotate_input(config));
  const SessionInputs input{opt["--drawing"], opt["--annotations"]};
  const int sessions = opt.count("--sessions") ? std::atoi(opt["--sessions"].c_str()) : 1;
  const int wait_s = opt.count("--wait-print") ? std::atoi(opt["--wait-print"].c_str()) : 60;
  nlohmann::json report = {{"sessions", nlohmann::json::array()}};
  int failures = 0;
  for (int s = 0; s < sessions && !g_stop; ++s) {
    ui.rewind();
    const SessionOutcome out = kiosk.run_session(ui, input);
    bool printed = false;
    report["sessions"].push_back(session_report(kiosk, ui, out, wait_s, &printed));
    failures += !printed;
    sd_notifyf(0, "STATUS=session %d/%d: %s", s + 1, sessions, kiosk.status_line().c_str());
    if (!ui.error().empty()) break;  // the rest of the script cannot mean anything now
  }
  // Jobs restored from before a restart (or still printing) finish before the run ends.
  if (!kiosk.wait_until_idle(std::chrono::seconds(wait_s))) ++failures;
  kiosk.stop();
  report["jobs"] = nlohmann::json::array();
  for (const auto& j : kiosk.jobs())
    report["jobs"].push_back({{"id", j.id},
                              {"session", j.session},
                              {"claim_code", j.claim_code},
                              {"state", cs::printer::to_string(j.state)},
                              {"reprint_of", j.reprint_of}});
  report["restore"] = kiosk.restore_note();
  report["status"] = kiosk.status_line();
  if (opt.count("--report")) std::ofstream(opt["--report"]) << report.dump(2) << "\n";
  sd_notify(0, "STOPPING=1");
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<Options> parsed = parse_arguments(argc, argv);
  if (!parsed) {
    usage();
    return 2;
  }
  Options& opt = *parsed;
  if (opt.count("--help")) {
    usage();
    return 0;
  }
  if (opt.count("--hash-pin")) {
    std::printf("%s\n", hash_staff_pin(opt["--hash-pin"]).c_str());
    return 0;
  }
  const KioskConfig config = load_config(opt);
  if (const int rc = run_staff_flags(config, opt); rc >= 0) return rc;

  ::signal(SIGTERM, on_signal);
  ::signal(SIGINT, on_signal);
  ::signal(SIGPIPE, SIG_IGN);

  Kiosk kiosk(config, make_kiosk_deps(config));
  kiosk.set_stop_flag(&g_stop);
  std::string error;
  if (!kiosk.start(&error)) {
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", error.c_str());
    sd_notifyf(0, "STATUS=cannot start: %s", error.c_str());
    return 1;
  }
  if (!kiosk.restore_note().empty())
    std::fprintf(stderr, "creatureshop-kiosk: %s\n", kiosk.restore_note().c_str());
  Watchdog watchdog(kiosk);
  sd_notify(0, "READY=1\nSTATUS=ready");
  return opt.count("--simulate") ? simulate(kiosk, config, opt) : serve(kiosk, config, opt);
}
