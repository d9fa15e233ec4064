// The daemon's touch UI seam (ui.backend = touch): one whole session of the Kiosk driven by
// make_touch_ui on the offscreen display with scripted fingers, as creatureshop-kiosk runs it
// with ui.display = offscreen and ui.input = script. The child touches attract, presses the
// shutter (the given drawing stands in for the camera), traces an outline on annotate with a
// finger, presses "make it" (the stand-in pipeline builds a cube), "print" and "done". The
// screens shown, the annotations the finger made and the queued job are checked. Also: a UI
// that cannot start (the kms display without /dev/dri/card0) leaves the daemon serving the
// print queue.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/kiosk.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/touch_ui_options.h"
#include "pipeline/io/annotations.h"
#include "session/touch_script.h"
#include "tests/doubles/session_ui_doubles.h"
#include "tests/firmware_host/kiosk_photo_util.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/printer_link/ipp_test_printer.h"
#include "touch_ui/annotate_controller.h"
#include "touch_ui/gl/touch_ui.h"

namespace cs::kiosk {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr int kScreenW = 960, kScreenH = 540;
constexpr int kDrawingW = 600, kDrawingH = 424;

class KioskTouchUi : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = cs::testing::make_temp_dir("kiosk-touch-ui");
    ASSERT_TRUE(cs::testing::write_test_drawing(work_ + "/drawing.png", kDrawingW, kDrawingH));
    const std::string stand_in = work_ + "/stand-in";
    cs::testing::write_stand_in_build(stand_in);
    config_.state_dir = work_ + "/state";
    config_.pipeline_command = stand_in;
    config_.printer_backend = "fake";  // no printer behind it: the job waits, queued
    config_.print_daily_cap = 0;
    config_.screen_width_px = kScreenW;
    config_.screen_height_px = kScreenH;
    config_.idle_timeout_s = 10;  // the script's waits give up after 2 x this
  }
  void TearDown() override { cs::testing::remove_tree(work_); }

  // The session's script: screen actions for the buttons, and on annotate a finger tracing
  // an ellipse around the drawing's blob, placed with the layout the touch UI's controller
  // has for this screen and drawing.
  std::string session_script() const {
    return session_script(cv::imread(work_ + "/drawing.png", cv::IMREAD_COLOR), {300, 212},
                          {150, 110});
  }
  std::string session_script(const cv::Mat& drawing, Eigen::Vector2d centre,
                             Eigen::Vector2d radii) const {
    const touch_ui::TouchUiOptions o = kiosk::touch_ui_options(config_, "offscreen", "script");
    ui::AnnotateController reference(o.screen, drawing, drawing.cols, drawing.rows);
    const ui::DrawingViewport vp = reference.viewport();
    std::string s = "0 press touch\n0 wait capture\n50 press shutter\n50 wait annotate\n";
    int64_t t = 100;
    for (int i = 0; i <= 45; ++i) {  // stops short of its start: a stroke, not a tap
      const double a = 2 * M_PI * i / 48;
      const Eigen::Vector2d p = vp.to_screen(
          {centre.x() + radii.x() * std::cos(a), centre.y() + radii.y() * std::sin(a)});
      s += std::to_string(t) + (i == 0 ? " down 0 " : " move 0 ") +
           std::to_string(std::lround(p.x())) + " " + std::to_string(std::lround(p.y())) + "\n";
      t += 16;
    }
    s += std::to_string(t) + " up 0\n";
    t += 200;
    const std::string at = std::to_string(t);
    // Print asks first ("Print this one?"): tap Yes.
    const Eigen::Vector2d yes = ui::print_confirm_layout(o.screen).find("print_yes")->rect.centre();
    s += at + " press make_it\n" + at + " wait preview\n" + at + " press print\n" + at + " tap " +
         std::to_string(std::lround(yes.x())) + " " + std::to_string(std::lround(yes.y())) + "\n" +
         at + " wait ticket\n" + at + " press done\n" + at + " wait attract\n";
    return s;
  }

  std::string work_;
  KioskConfig config_;
};

TEST_F(KioskTouchUi, OneSessionOnTheTouchUiShowsEveryScreenAndQueuesTheJob) {
  std::string error;
  const std::string script = session_script();
  auto events = parse_touch_script(script, "session.touch");
  ASSERT_TRUE(events) << events.error().message << "\n" << script;
  touch_ui::TouchUiOptions options = kiosk::touch_ui_options(config_, "offscreen", "script");
  options.input_options.script = *events;
  options.input_options.script_name = "session.touch";
  options.live_model = false;
  auto made = touch_ui::make_touch_ui(options);
  ASSERT_TRUE(made) << made.error().message;
  cs::testing::RecordingSessionUi ui(**made);  // the touch UI shows it; the screens are kept

  Kiosk kiosk(config_, make_kiosk_deps(config_));
  ASSERT_TRUE(kiosk.start(&error)) << error;
  const SessionOutcome out = kiosk.run_session(ui, {work_ + "/drawing.png", ""});
  // The script has ended: the next session sees the UI end without a touch.
  const SessionOutcome after = kiosk.run_session(ui, {work_ + "/drawing.png", ""});
  const std::string input_error = dynamic_cast<touch_ui::TouchUi&>(**made).input_error();
  kiosk.stop();

  EXPECT_EQ(input_error, "");  // every `wait` saw its screen
  using S = SessionState;
  std::vector<S> states;
  for (const auto& [state, message] : ui.shown()) {
    states.push_back(state);
    EXPECT_EQ(message, "") << to_string(state);  // no refusal, no build failure
  }
  EXPECT_EQ(states, (std::vector<S>{S::kAttract, S::kCapture, S::kAnnotate, S::kBuild, S::kPreview,
                                    S::kPrint, S::kTicket, S::kAttract, S::kAttract}));
  ASSERT_TRUE(out.queued) << out.message;
  EXPECT_EQ(out.final_state, S::kAttract);
  EXPECT_TRUE(is_claim_code(out.claim_code)) << out.claim_code;
  EXPECT_FALSE(after.started);

  // The finger's outline is the session's annotations: one part around the blob.
  const std::string dir = config_.state_dir + "/sessions/" + out.session_id;
  AnnotationLoadOptions load;
  load.drawing_size = Eigen::Vector2i(kDrawingW, kDrawingH);
  const AnnotationLoadResult annotations =
      parse_annotations(cs::testing::read_file(dir + "/annotations.json"), load);
  ASSERT_TRUE(annotations.ok());
  ASSERT_EQ(annotations.annotations->parts.size(), 1u);
  const auto& outline = annotations.annotations->parts[0].outline;
  ASSERT_GE(outline.size(), 8u);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : outline) centre += p;
  centre /= static_cast<double>(outline.size());
  EXPECT_NEAR(centre.x(), 300, 25);  // in drawing pixels: the screen mapping was undone
  EXPECT_NEAR(centre.y(), 212, 25);

  const auto job = kiosk.job(out.job_id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, printer::JobState::kQueued);
  EXPECT_EQ(job->session, out.session_id);
  EXPECT_EQ(job->claim_code, out.claim_code);
  EXPECT_TRUE(fs::exists(dir + "/ticket.json"));
}

// ui.display = kms on a machine without /dev/dri/card0: a journal line that says why, and the
// daemon stays up serving the print queue until SIGTERM.
TEST_F(KioskTouchUi, ADaemonWhoseTouchUiCannotStartKeepsServingTheQueue) {
  if (fs::exists("/dev/dri/card0")) GTEST_SKIP() << "this machine has a KMS display";
  const std::string conf = work_ + "/kiosk.conf";
  std::ofstream(conf) << "ui.backend = touch\nui.display = kms\nui.input = libinput\n"
                      << "printer.backend = fake\ncamera.backend = file\ncamera.device = " << work_
                      << "/no-photos\n";
  const std::string log = work_ + "/daemon.log";
  const int pid = cs::testing::start_process(
      {cs::testing::kiosk_binary(), "--config", conf, "--state-dir", work_ + "/daemon"}, log);
  ASSERT_GT(pid, 0);
  std::string text;
  for (int i = 0; i < 100 && text.find("serving the print queue") == std::string::npos; ++i) {
    std::this_thread::sleep_for(50ms);
    text = cs::testing::read_file(log);
  }
  std::this_thread::sleep_for(300ms);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the daemon exited:\n" << text;  // still up
  ::kill(pid, SIGTERM);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  EXPECT_NE(text.find("the touch UI (display kms, input libinput) did not start"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("/dev/dri/card0"), std::string::npos) << text;
}

}  // namespace
}  // namespace cs::kiosk

namespace cs::kiosk {
namespace {

// The daemon's own loop (no --simulate): ui.backend = touch on the offscreen display with the
// fingers of --touch-script, a photo from the file camera through capture. It runs the
// session, queues the job, then (the script has ended) says so and serves the queue until
// SIGTERM.
TEST_F(KioskTouchUi, TheDaemonRunsTouchUiSessionsUntilItsInputEnds) {
  fs::create_directories(work_ + "/photos");
  const cv::Point offset = cs::testing::centred_on_sheet({564, 352});
  std::string error;
  ASSERT_TRUE(
      cs::testing::write_template_photo(cs::testing::source_path("examples/pig/drawing.png"),
                                        work_ + "/photos/still.png", offset, 12, 14, &error))
      << error;
  // The rectified sheet is 1754 x 1240; the finger circles the pig in its middle.
  const std::string script = session_script(cv::Mat(1240, 1754, CV_8UC3, cv::Scalar(250, 250, 250)),
                                            {offset.x + 282.0, offset.y + 176.0}, {250, 160});
  std::ofstream(work_ + "/session.touch") << script;
  const std::string conf = work_ + "/kiosk.conf";
  std::ofstream(conf) << "ui.backend = touch\nui.display = offscreen\nui.input = script\n"
                      << "screen.width_px = " << kScreenW << "\nscreen.height_px = " << kScreenH
                      << "\ntimeouts.idle_s = 10\nprint.daily_cap = 0\nprinter.backend = fake\n"
                      << "camera.backend = file\ncamera.device = " << work_ << "/photos\n"
                      << "pipeline.command = " << config_.pipeline_command << "\n";
  const std::string log = work_ + "/daemon.log", state = work_ + "/daemon";
  const int pid =
      cs::testing::start_process({cs::testing::kiosk_binary(), "--config", conf, "--state-dir",
                                  state, "--touch-script", work_ + "/session.touch"},
                                 log);
  ASSERT_GT(pid, 0);
  std::string text;
  for (int i = 0; i < 600 && text.find("serving the print queue") == std::string::npos; ++i) {
    std::this_thread::sleep_for(50ms);
    text = cs::testing::read_file(log);
  }
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the daemon exited:\n" << text;
  ::kill(pid, SIGTERM);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  EXPECT_NE(text.find("touch UI up (display offscreen, input script)"), std::string::npos) << text;
  EXPECT_NE(text.find("ended on attract"), std::string::npos) << text;
  // Every `wait` of the script saw its screen: a failed one is named after "input ended".
  EXPECT_NE(text.find("the touch UI's input ended; serving the print queue only"),
            std::string::npos)
      << text;
  auto queue = printer::JobQueue::open(state + "/jobs.sqlite");
  ASSERT_TRUE(queue) << queue.error().message;
  const auto jobs = (*queue)->list();
  ASSERT_EQ(jobs.size(), 1u) << text;
  EXPECT_EQ(jobs[0].state, printer::JobState::kQueued);
  EXPECT_TRUE(is_claim_code(jobs[0].claim_code));
  EXPECT_TRUE(fs::exists(state + "/sessions/" + jobs[0].session + "/ticket.json"));
}

}  // namespace
}  // namespace cs::kiosk
