// The creatureshop-kiosk binary end to end: --simulate against the fake USB printer bridged
// to a real ippeveprinter; SIGKILL at every job state and restart; a soak run; sd_notify.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "firmware_host/kiosk_config.h"
#include "pipeline/capture/camera_calibration.h"
#include "pipeline/io/annotations.h"
#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"
#include "tests/firmware_host/kiosk_photo_util.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/printer_link/ipp_test_printer.h"
#include "touch_ui/annotate_controller.h"

using namespace std::chrono_literals;
using cs::printer::JobState;
using cs::testing::read_file;
namespace fs = std::filesystem;

namespace {

class KioskDaemon : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = cs::testing::make_temp_dir("kiosk");
    state_ = work_ + "/state";
    ASSERT_TRUE(cs::testing::write_test_drawing(work_ + "/drawing.png", 600, 424));
    std::ofstream(work_ + "/annotations.json")
        << R"({"format":"creatureshop.annotations","version":1,"parts":[]})";
    // Stand-in for `creatureshop build` (cli.md) where a test is about the kiosk, not the
    // model: it writes the cube as <out>/creature.3mf, atomically, in milliseconds. The
    // end-to-end test runs the real CLI instead.
    stand_in_ = work_ + "/creatureshop-stand-in";
    cs::testing::write_stand_in_build(stand_in_);
    write_conf("print.daily_cap = 0\nprint.minutes_per_job = 90\n");
  }
  // kiosk.conf with `lines`; the pipeline is the stand-in unless `lines` names another.
  void write_conf(const std::string& lines) {
    std::ofstream conf(work_ + "/kiosk.conf");
    if (lines.find("pipeline.command") == std::string::npos)
      conf << "pipeline.command = " << stand_in_ << "\n";
    conf << lines;
  }
  void TearDown() override {
    peer_.reset();
    if (!std::getenv("CS_KEEP_TEST_DIRS")) cs::testing::remove_tree(work_);
  }
  void start_printer(const std::string& script_body = "") {
    std::string command = "/bin/true";
    if (!script_body.empty()) {
      command = work_ + "/job.sh";
      cs::testing::write_shell_script(command, script_body);
    }
    peer_ = std::make_unique<cs::testing::IppTestPrinter>(command);
    ASSERT_TRUE(peer_->running()) << peer_->error();
  }
  std::vector<std::string> simulate_args(int sessions, const std::string& extra_peer = "") {
    return {cs::testing::kiosk_binary(),
            "--config",
            work_ + "/kiosk.conf",
            "--state-dir",
            state_,
            "--simulate",
            "--drawing",
            work_ + "/drawing.png",
            "--annotations",
            work_ + "/annotations.json",
            "--printer-peer",
            "127.0.0.1:" + std::to_string(peer_->port()) + extra_peer,
            "--sessions",
            std::to_string(sessions),
            "--wait-print",
            "30",
            "--report",
            work_ + "/report.json"};
  }
  int complete_copies(const std::string& model) const {
    const std::string want = read_file(model);
    int n = 0;
    for (const auto& doc : peer_->documents()) n += read_file(doc) == want;
    return n;
  }
  nlohmann::json report() const {
    return nlohmann::json::parse(read_file(work_ + "/report.json"), nullptr, false);
  }

  std::string work_, state_, stand_in_;
  std::unique_ptr<cs::testing::IppTestPrinter> peer_;
};

TEST_F(KioskDaemon, SimulatedSessionPrintsTheBuiltModelByteForByte) {
  start_printer();
  auto run = cs::testing::run_process(simulate_args(1), 60);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto r = report();
  ASSERT_TRUE(r.is_object()) << run.output;
  ASSERT_EQ(r["sessions"].size(), 1u);
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["job_state"], "done");
  const std::string session = s["session"];
  const std::string claim = s["claim_code"];
  const std::string built = state_ + "/sessions/" + session + "/build/creature.3mf";
  ASSERT_TRUE(fs::exists(built));
  auto docs = peer_->documents();
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(read_file(docs[0]), read_file(built));  // what the printer got is the model
  std::string lower = claim;  // ippeveprinter names the file after the job, lowercased
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  EXPECT_NE(docs[0].find(lower), std::string::npos) << docs[0];  // job name = claim code
  // The ticket the child takes home.
  const std::string dir = state_ + "/sessions/" + session;
  EXPECT_TRUE(fs::exists(dir + "/ticket_qr.png"));
  EXPECT_TRUE(fs::exists(dir + "/thumbnail.png"));
  EXPECT_NE(read_file(dir + "/ticket.json").find(claim), std::string::npos);
  EXPECT_NE(read_file(dir + "/autosave.json").find("\"state\": \"attract\""), std::string::npos);
  // The child's drawing never appears in the daemon's output.
  EXPECT_EQ(run.output.find("drawing.png"), std::string::npos) << run.output;
}

// The product end to end: a camera photo (the pig drawing on the template sheet, tilted and
// rotated, on a table) played by the file camera, the capture pipeline, a replayed touch
// session, the real `creatureshop build` as the pipeline worker, the fake USB printer bridged
// to ippeveprinter. The printer must receive exactly the creature.3mf that the build wrote.
TEST_F(KioskDaemon, TouchScriptedSessionFromAPhotoPrintsTheRealBuildByteForByte) {
  start_printer();
  fs::create_directories(work_ + "/photos");
  const std::string pig = cs::testing::source_path("examples/pig/drawing.png");
  const cv::Point offset = cs::testing::centred_on_sheet({564, 352});
  std::string error;
  ASSERT_TRUE(
      cs::testing::write_template_photo(pig, work_ + "/photos/still.png", offset, 12, 14, &error))
      << error;
  // The rectified drawing is the whole sheet: the pig's annotations move onto it.
  ASSERT_TRUE(cs::testing::write_annotations_on_sheet(
      cs::testing::source_path("examples/pig/annotations.json"), work_ + "/pig_on_sheet.json",
      offset, &error))
      << error;
  write_conf("print.daily_cap = 0\ntimeouts.idle_s = 5\npipeline.threads = 1\npipeline.command = " +
             cs::testing::cli_binary() + "\n");
  auto run = cs::testing::run_process(
      {cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf", "--state-dir", state_,
       "--simulate", "--photos", work_ + "/photos", "--annotations", work_ + "/pig_on_sheet.json",
       "--touch-script", cs::testing::kiosk_data("full_session.touch"), "--printer-peer",
       "127.0.0.1:" + std::to_string(peer_->port()), "--wait-print", "60", "--report",
       work_ + "/report.json"},
      240);
  const auto r = report();
  ASSERT_TRUE(r.is_object()) << run.output;
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  const std::string dir = state_ + "/sessions/" + s["session"].get<std::string>();
  // Capture ran: the rectified A4 sheet at 150 dpi, the photo deleted after it.
  const cv::Mat drawing = cv::imread(dir + "/drawing.png");
  EXPECT_EQ(drawing.size(), cv::Size(1754, 1240)) << run.output;
  EXPECT_FALSE(fs::exists(dir + "/photo.png"));
  EXPECT_GT(s["viewfinder_frames"].get<int>(), 0);
  const std::string build = dir + "/build";
  ASSERT_TRUE(fs::exists(build + "/report.json")) << "the real CLI did not run\n" << run.output;
  if (!fs::exists(build + "/creature.3mf")) {
    // cli.md: an output the CLI cannot write yet is named in report.json's warnings.
    const auto cli_report =
        nlohmann::json::parse(read_file(build + "/report.json"), nullptr, false);
    for (const auto& w : cli_report.value("warnings", nlohmann::json::array()))
      if (w.is_string() && w.get<std::string>().rfind("creature.3mf not written", 0) == 0)
        GTEST_SKIP() << "`creatureshop build` does not write creature.3mf yet (report.json: "
                     << w.get<std::string>() << "); this test runs once it does";
    FAIL() << "the build wrote no creature.3mf and did not say why\n" << run.output;
  }
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::string> screens = {"attract", "capture", "annotate", "capture", "annotate",
                                            "build",   "preview", "print",    "ticket",  "attract"};
  EXPECT_EQ(s["screens"].get<std::vector<std::string>>(), screens);
  EXPECT_EQ(s["job_state"], "done") << run.output;
  auto docs = peer_->documents();
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(read_file(docs[0]), read_file(build + "/creature.3mf"));
}

// A touch script drives the state machine: cancel on capture ends the session with nothing
// built or queued; a malformed script stops before the kiosk starts, with FILE:LINE; a
// failed `expect` ends the run with FILE:LINE in the report.
TEST_F(KioskDaemon, TouchScriptsCancelAndFailWithFileAndLine) {
  start_printer();
  auto with_script = [&](const std::string& text) {
    std::ofstream(work_ + "/s.touch") << text;
    auto args = simulate_args(1);
    args.insert(args.end(), {"--touch-script", work_ + "/s.touch"});
    return cs::testing::run_process(args, 60);
  };
  auto run = with_script("0 tap 10 10\n0 wait capture\n50 tap 20 20   # the close button\n");
  EXPECT_EQ(run.exit_code, 1) << run.output;  // no job
  auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  EXPECT_EQ(r["sessions"][0]["screens"].get<std::vector<std::string>>(),
            (std::vector<std::string>{"attract", "capture", "attract"}));
  EXPECT_EQ(r["sessions"][0]["job_id"], 0);
  const std::string dir = state_ + "/sessions/" + r["sessions"][0]["session"].get<std::string>();
  EXPECT_FALSE(fs::exists(dir + "/build"));
  EXPECT_FALSE(fs::exists(dir + "/drawing.png"));

  run = with_script("0 press touch\n10 tap 5\n");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(work_ + "/s.touch:2: tap needs"), std::string::npos) << run.output;

  run = with_script("0 press touch\n0 wait capture\n10 press shutter\n20 expect preview\n");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  EXPECT_EQ(r["sessions"][0]["script_error"],
            work_ + "/s.touch:4: expected `preview`, the kiosk shows `annotate`");
  EXPECT_TRUE(peer_->documents().empty());
}

// `args` with the touch script `text` (written to s.touch) and, when `photos` is set, the
// file camera on that folder instead of --drawing.
std::vector<std::string> with_script(std::vector<std::string> args, const std::string& work,
                                     const std::string& text, const std::string& photos = "") {
  std::ofstream(work + "/s.touch") << text;
  args.insert(args.end(), {"--touch-script", work + "/s.touch"});
  if (!photos.empty()) {
    const auto d = std::find(args.begin(), args.end(), "--drawing");
    *(d + 1) = photos;
    *d = "--photos";
  }
  return args;
}

std::vector<std::string> strings(const nlohmann::json& j) {
  return j.get<std::vector<std::string>>();
}

// No camera: a touch on attract does not start a session; the child is told, staff see why.
TEST_F(KioskDaemon, AMissingCameraKeepsTheKioskOnAttract) {
  start_printer();
  auto run = cs::testing::run_process(
      with_script(simulate_args(1), work_, "0 press touch\n50 expect attract\n100 press touch\n",
                  work_ + "/no-such-folder"),
      30);
  EXPECT_EQ(run.signal, 0) << run.output;
  EXPECT_EQ(run.exit_code, 1) << run.output;  // nothing printed
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "");
  EXPECT_EQ(strings(s["screens"]), (std::vector<std::string>{"attract", "attract", "attract"}));
  EXPECT_EQ(strings(s["messages"]),
            (std::vector<std::string>(2, "The camera is resting: please ask staff")));
  EXPECT_EQ(s["session"], "");  // no session folder was made
  EXPECT_NE(r["status"].get<std::string>().find("camera: resting (no_device"), std::string::npos)
      << r["status"];
}

// A photo without a sheet: the child stays on capture with the capture stage's instruction,
// nothing is written as the drawing; the viewfinder ran while capture was shown.
TEST_F(KioskDaemon, ARefusedPhotoStaysOnCaptureWithTheChildsInstruction) {
  start_printer();
  fs::create_directories(work_ + "/photos");
  ASSERT_TRUE(cs::testing::write_empty_table_photo(work_ + "/photos/table.png"));
  // The kiosk's calibration (camera.calibration) is loaded with the camera.
  cs::capture::CameraCalibration calibration;
  calibration.image_size = cv::Size(1600, 1200);
  calibration.camera_matrix = (cv::Mat_<double>(3, 3) << 1400, 0, 800, 0, 1400, 600, 0, 0, 1);
  calibration.dist_coeffs = cv::Mat::zeros(1, 5, CV_64F);
  calibration.views = 6;
  ASSERT_TRUE(cs::capture::save_calibration(work_ + "/camera.yaml", calibration));
  write_conf("camera.calibration = " + work_ + "/camera.yaml\n");
  auto run = cs::testing::run_process(
      with_script(simulate_args(1), work_,
                  "0 press touch\n0 wait capture\n500 press shutter\n500 expect capture\n"
                  "550 press cancel\n",
                  work_ + "/photos"),
      30);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  EXPECT_EQ(strings(s["screens"]),
            (std::vector<std::string>{"attract", "capture", "capture", "attract"}));
  EXPECT_EQ(strings(s["messages"]),
            (std::vector<std::string>{"Hold your drawing under the camera"}));
  EXPECT_GE(s["viewfinder_frames"].get<int>(), 3);  // 15 fps for half a second
  const std::string dir = state_ + "/sessions/" + s["session"].get<std::string>();
  EXPECT_FALSE(fs::exists(dir + "/drawing.png"));
  EXPECT_NE(run.output.find("capture refused: no_sheet"), std::string::npos) << run.output;
  EXPECT_NE(r["status"].get<std::string>().find("camera: file open, calibrated"), std::string::npos)
      << r["status"];
}

// Staff mode through the UI: a wrong PIN is refused (the kiosk stays on attract), the right
// one opens the staff screen, whose reprint and cancel change the queue as the --staff-*
// commands do; a staff command on a child's screen is ignored; exit returns to attract.
TEST_F(KioskDaemon, StaffModeThroughTheUiChecksThePinAndActsOnJobs) {
  start_printer();
  const std::string pin = "pin_hash = " + cs::kiosk::hash_staff_pin("4711") + "\n";
  write_conf("print.daily_cap = 0\nstaff." + pin);
  ASSERT_EQ(cs::testing::run_process(simulate_args(1), 60).exit_code, 0);  // job 1, done
  write_conf("print.daily_cap = 0\nprint.staff_approval = true\nstaff." + pin);
  auto run = cs::testing::run_process(
      with_script(simulate_args(1), work_,
                  "0 staff cancel 1      # not the staff screen: ignored\n"
                  "0 pin 1234\n0 expect attract\n"
                  "10 pin 4711\n10 wait staff\n"
                  "20 staff reprint 1\n30 staff cancel 2\n40 staff cancel 1\n"
                  "50 staff exit\n50 wait attract\n"),
      30);
  auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  EXPECT_EQ(strings(s["screens"]), (std::vector<std::string>{"attract", "attract", "staff", "staff",
                                                             "staff", "staff", "attract"}));
  const auto messages = strings(s["messages"]);
  ASSERT_EQ(messages.size(), 4u) << s["messages"];
  EXPECT_EQ(messages[0], "Wrong PIN");
  EXPECT_EQ(messages[1], "job 1 reprinted as job 2");
  EXPECT_EQ(messages[2], "job 2 cancelled");
  EXPECT_EQ(messages[3].rfind("job 1: ", 0), 0u) << messages[3];  // done is final
  ASSERT_EQ(r["jobs"].size(), 2u);
  EXPECT_EQ(r["jobs"][0]["state"], "done");
  EXPECT_EQ(r["jobs"][1]["state"], "cancelled");
  EXPECT_EQ(r["jobs"][1]["reprint_of"], 1);
  EXPECT_EQ(peer_->documents().size(), 1u);  // the cancelled reprint never went out
  // The staff gesture on a child's screen (capture) ends that session on staff exit.
  run = cs::testing::run_process(
      with_script(simulate_args(1), work_,
                  "0 press touch\n0 wait capture\n10 pin 4711\n10 wait staff\n20 staff exit\n"
                  "20 wait attract\n"),
      30);
  r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  EXPECT_EQ(strings(r["sessions"][0]["screens"]),
            (std::vector<std::string>{"attract", "capture", "staff", "attract"}));
  const std::string dir = state_ + "/sessions/" + r["sessions"][0]["session"].get<std::string>();
  EXPECT_NE(read_file(dir + "/autosave.json").find("\"state\": \"attract\""), std::string::npos);
}

// Five wrong PINs lock staff mode for 60 s: the right PIN is refused meanwhile.
TEST_F(KioskDaemon, WrongPinsLockStaffModeOut) {
  start_printer();
  write_conf("staff.pin_hash = " + cs::kiosk::hash_staff_pin("4711") + "\n");
  std::string script;
  for (int i = 0; i < 5; ++i)
    script += std::to_string(i * 10) + " pin 000" + std::to_string(i) + "\n";
  script += "60 pin 4711\n60 expect attract\n";
  auto run = cs::testing::run_process(with_script(simulate_args(1), work_, script), 30);
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  const auto messages = strings(s["messages"]);
  ASSERT_EQ(messages.size(), 6u) << s["messages"];
  for (int i = 0; i < 4; ++i) EXPECT_EQ(messages[i], "Wrong PIN");
  EXPECT_EQ(messages[4], "Too many wrong PINs: staff mode is locked for 60 s");
  EXPECT_EQ(messages[5].rfind("Too many wrong PINs: try again in ", 0), 0u) << messages[5];
  for (const auto& screen : strings(s["screens"])) EXPECT_EQ(screen, "attract");
}

// Build volume: a model too big for the printer is rebuilt at the height that fits (the
// configured fallback volume, as plain ippeveprinter reports none), and printed at it; one
// that fits only below print.min_height_mm (the printer's own printer-volume-supported) is
// refused with a message for the child and the numbers for staff.
class KioskBuildVolume : public KioskDaemon {
 protected:
  void SetUp() override {
    KioskDaemon::SetUp();
    // A stand-in build that honours --print-height-mm: a 1.5 : 0.5 : 1 box.
    ASSERT_TRUE(cs::testing::write_box_3mf(work_ + "/box80.3mf", 120, 40, 80));
    ASSERT_TRUE(cs::testing::write_box_3mf(work_ + "/box66.6.3mf", 99.9, 33.3, 66.6));
    stand_in_ = work_ + "/box-build";
    std::ofstream(stand_in_) << "#!/bin/sh\nwhile [ $# -gt 0 ]; do\n"
                                "  [ \"$1\" = --out ] && out=\"$2\"\n"
                                "  [ \"$1\" = --print-height-mm ] && h=\"$2\"\n  shift\ndone\n"
                                "echo \"$h\" >> '"
                             << work_ << "/heights.log'\n[ -f '" << work_
                             << "/box'\"$h\".3mf ] || exit 3\nmkdir -p \"$out\" && cp '" << work_
                             << "/box'\"$h\"'.3mf' \"$out/.c.tmp\" && mv \"$out/.c.tmp\" "
                                "\"$out/creature.3mf\"\n";
    fs::permissions(stand_in_, fs::perms::owner_all);
  }
};

TEST_F(KioskBuildVolume, ATooBigModelIsScaledDownToFit) {
  start_printer();
  write_conf("print.daily_cap = 0\ntimeouts.idle_s = 5\nprinter.build_volume_mm = 100, 100, 100\n");
  auto run = cs::testing::run_process(
      with_script(simulate_args(1), work_,
                  "0 press touch\n0 wait capture\n10 press shutter\n10 wait annotate\n"
                  "1000 press make_it\n1000 wait preview\n1010 press print\n1010 wait ticket\n"
                  "1020 press done\n"),
      60);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  EXPECT_EQ(r["sessions"][0]["job_state"], "done") << run.output;
  EXPECT_EQ(read_file(work_ + "/heights.log"), "80\n66.6\n");
  const std::string dir = state_ + "/sessions/" + r["sessions"][0]["session"].get<std::string>();
  const auto ticket = nlohmann::json::parse(read_file(dir + "/ticket.json"), nullptr, false);
  EXPECT_DOUBLE_EQ(ticket.value("print_height_mm", 0.0), 66.6) << read_file(dir + "/ticket.json");
  EXPECT_NE(read_file(dir + "/autosave.json").find("\"print_height_mm\": 66.6"), std::string::npos);
  EXPECT_NE(run.output.find("scaled from 80"), std::string::npos) << run.output;
  auto docs = peer_->documents();
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(read_file(docs[0]), read_file(work_ + "/box66.6.3mf"));
}

TEST_F(KioskBuildVolume, AModelThatFitsOnlyBelowTheMinimumHeightIsRefused) {
  // The 3D printer of the PWG 5100.21 tests with a 30 mm cube of a build volume.
  std::string conf = read_file(cs::testing::source_path("tests/data/printer_link/printer_3d.conf"));
  const auto at = conf.find("ATTR collection printer-volume-supported");
  ASSERT_NE(at, std::string::npos);
  conf = conf.substr(0, at) +
         "ATTR collection printer-volume-supported {MEMBER integer x-dimension 30 MEMBER integer "
         "y-dimension 30 MEMBER integer z-dimension 30}\n" +
         conf.substr(conf.find('\n', at) + 1);
  std::ofstream(work_ + "/small_3d.conf") << conf;
  peer_ = std::make_unique<cs::testing::IppTestPrinter>("/bin/true", work_ + "/small_3d.conf");
  ASSERT_TRUE(peer_->running()) << peer_->error();
  // The fallback is larger: the printer's own figure wins.
  write_conf(
      "print.daily_cap = 0\nprint.min_height_mm = 60\nprinter.build_volume_mm = 500,500,500\n");
  auto run = cs::testing::run_process(
      with_script(simulate_args(1), work_,
                  "0 press touch\n0 wait capture\n10 press shutter\n10 wait annotate\n"
                  "1500 press make_it\n1500 expect annotate\n1510 press cancel\n"),
      60);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  EXPECT_EQ(strings(s["screens"]), (std::vector<std::string>{"attract", "capture", "annotate",
                                                             "build", "annotate", "attract"}));
  EXPECT_EQ(s["message"],
            "we could not build your creature: it is too big for our printer, please ask staff");
  EXPECT_EQ(s["job_id"], 0);
  EXPECT_EQ(read_file(work_ + "/heights.log"), "80\n");  // no second build below the minimum
  const std::string status = r["status"];
  EXPECT_NE(status.find("model 120.0 x 40.0 x 80.0 mm at 80.0 mm fits the build volume 30.0 x "
                        "30.0 x 30.0 mm only at 20.0 mm, below print.min_height_mm 60.0"),
            std::string::npos)
      << status;
  EXPECT_TRUE(peer_->documents().empty());
}

// Touch strokes become annotations: a finger traces around the drawing's blob on the annotate
// screen and taps "make it"; the daemon writes exactly the file that uilogic's annotate
// controller makes from the same events, and builds from it.
TEST_F(KioskDaemon, StrokesOnTheAnnotateScreenBecomeTheAnnotationFile) {
  start_printer();
  const cv::Mat drawing = cv::imread(work_ + "/drawing.png");  // 600 x 424, blob in the middle
  ASSERT_FALSE(drawing.empty());
  cs::ui::ScreenConfig screen;  // the kiosk's defaults, 1920 x 1080 on 344 x 194 mm
  cs::ui::AnnotateController expected(screen, drawing, drawing.cols, drawing.rows);
  // A loop 12 px outside the blob [200, 400) x [141, 282), in image pixels, then on screen.
  std::vector<Eigen::Vector2d> loop;
  const double x0 = 188, x1 = 412, y0 = 129, y1 = 294;
  for (int i = 0; i < 40; ++i) {
    const double t = i / 10.0;  // four sides of ten steps each, clockwise
    const int side = i / 10;
    const double f = t - side;
    const Eigen::Vector2d a[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    loop.push_back(a[side] + f * (a[(side + 1) % 4] - a[side]));
  }
  std::string script = "0 press touch\n0 wait capture\n10 press shutter\n10 wait annotate\n";
  int64_t t = 100;
  auto event = [&](cs::ui::TouchPoint::Phase phase, const Eigen::Vector2d& image) {
    const Eigen::Vector2d p = expected.viewport().to_screen(image);
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    cs::ui::TouchPoint touch{phase, 0, static_cast<double>(x), static_cast<double>(y), t};
    expected.handle(touch);
    const char* name = phase == cs::ui::TouchPoint::Phase::kDown   ? "down"
                       : phase == cs::ui::TouchPoint::Phase::kMove ? "move"
                                                                   : "up";
    script += std::to_string(t) + " " + name + " 0";
    if (phase != cs::ui::TouchPoint::Phase::kUp)
      script += " " + std::to_string(x) + " " + std::to_string(y);
    script += "\n";
    t += 16;
  };
  event(cs::ui::TouchPoint::Phase::kDown, loop[0]);
  for (std::size_t i = 1; i < loop.size(); ++i) event(cs::ui::TouchPoint::Phase::kMove, loop[i]);
  event(cs::ui::TouchPoint::Phase::kMove, loop[0]);
  event(cs::ui::TouchPoint::Phase::kUp, loop[0]);
  ASSERT_TRUE(expected.editor().valid()) << expected.view().message;
  const std::string want = cs::write_annotations(expected.editor().annotations());
  script += std::to_string(t + 50) + " tap 1800 1000   # make it\n" + std::to_string(t + 50) +
            " wait preview\n" + std::to_string(t + 60) + " press print\n" + std::to_string(t + 60) +
            " wait ticket\n" + std::to_string(t + 70) + " press done\n";
  // No --annotations: the file can only come from the strokes.
  auto args = with_script(simulate_args(1), work_, script);
  const auto a = std::find(args.begin(), args.end(), "--annotations");
  args.erase(a, a + 2);
  auto run = cs::testing::run_process(args, 60);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 1u) << run.output;
  const auto& s = r["sessions"][0];
  EXPECT_EQ(s["script_error"], "") << run.output;
  EXPECT_EQ(s["job_state"], "done") << run.output;
  const std::string dir = state_ + "/sessions/" + s["session"].get<std::string>();
  const std::string got = read_file(dir + "/annotations.json");
  EXPECT_EQ(got, want);
  // And it is the blob's outline: one part, its outline within the traced loop, snapped
  // onto the blob's edges.
  cs::AnnotationLoadOptions options;
  options.drawing_size = Eigen::Vector2i(drawing.cols, drawing.rows);
  const auto parsed = cs::parse_annotations(got, options);
  ASSERT_TRUE(parsed.ok()) << got;
  ASSERT_EQ(parsed.annotations->parts.size(), 1u);
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (const auto& p : parsed.annotations->parts[0].outline) {
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
    lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
  }
  // Traced 12 px outside; snapped to within 4 px of the blob's edges.
  EXPECT_NEAR(lo_x, 200, 4);
  EXPECT_NEAR(hi_x, 399, 4);
  EXPECT_NEAR(lo_y, 141, 4);
  EXPECT_NEAR(hi_y, 281, 4);
  std::printf(
      "strokes -> outline of %zu points, bbox [%.1f, %.1f] x [%.1f, %.1f] (blob [200, "
      "400) x [141, 282))\n",
      parsed.annotations->parts[0].outline.size(), lo_x, hi_x, lo_y, hi_y);
}

TEST_F(KioskDaemon, StaffListAndReprintFromTheCommandLine) {
  start_printer();
  ASSERT_EQ(cs::testing::run_process(simulate_args(1), 60).exit_code, 0);
  auto list =
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-list"},
                               10);
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("\tdone\t"), std::string::npos) << list.output;
  auto reprint =
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-reprint", "1"},
                               10);
  ASSERT_EQ(reprint.exit_code, 0) << reprint.output;
  auto cancel =
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-cancel", "2"},
                               10);
  EXPECT_EQ(cancel.exit_code, 0) << cancel.output;
  auto opened = cs::printer::JobQueue::open(state_ + "/jobs.sqlite");
  ASSERT_TRUE(opened) << opened.error().message;
  const auto& queue = *opened;
  EXPECT_EQ(queue->get(2)->state, JobState::kCancelled);
  EXPECT_EQ(queue->get(2)->reprint_of, 1);
}

TEST_F(KioskDaemon, DailyCapRefusesTheSecondPrintAndStaffApprovalHoldsJobs) {
  start_printer();
  // The refused session is left on preview; the idle timeout ends it.
  write_conf("print.daily_cap = 1\ntimeouts.idle_s = 5\n");
  auto run = cs::testing::run_process(simulate_args(2), 60);
  EXPECT_EQ(run.exit_code, 1) << run.output;  // one session did not print
  auto r = report();
  ASSERT_EQ(r["sessions"].size(), 2u);
  EXPECT_EQ(r["sessions"][0]["job_state"], "done");
  EXPECT_EQ(r["sessions"][1]["job_id"], 0);
  EXPECT_EQ(r["sessions"][1]["message"], "daily print limit reached");
  EXPECT_EQ(peer_->documents().size(), 1u);
  // With staff approval the job waits, unsent, until staff approve it.
  write_conf("print.daily_cap = 0\nprint.staff_approval = true\n");
  run = cs::testing::run_process(simulate_args(1), 60);
  r = report();
  ASSERT_EQ(r["sessions"].size(), 1u);
  EXPECT_EQ(r["sessions"][0]["job_state"], "queued") << run.output;
  EXPECT_EQ(peer_->documents().size(), 1u);
  const std::string id = std::to_string(r["sessions"][0]["job_id"].get<int>());
  EXPECT_EQ(
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-approve", id},
                               10)
          .exit_code,
      0);
  run = cs::testing::run_process(simulate_args(0), 60);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(peer_->documents().size(), 2u);
}

TEST_F(KioskDaemon, APipelineCrashEndsTheSessionNotTheDaemon) {
  start_printer();
  const std::string pipeline = work_ + "/creatureshop";
  cs::testing::write_shell_script(pipeline, "kill -SEGV $$");
  // After the failed build the child is back on annotate; the idle timeout ends the session.
  write_conf("print.daily_cap = 0\ntimeouts.idle_s = 5\npipeline.command = " + pipeline + "\n");
  auto args = simulate_args(2);
  auto run = cs::testing::run_process(args, 60);
  EXPECT_EQ(run.signal, 0) << run.output;
  EXPECT_EQ(run.exit_code, 1) << run.output;  // no session printed, but it ran to the end
  const auto r = report();
  ASSERT_EQ(r["sessions"].size(), 2u) << run.output;
  for (const auto& session : r["sessions"]) {
    EXPECT_EQ(session["job_id"], 0);
    EXPECT_NE(session["message"].get<std::string>().find("crashed"), std::string::npos);
    const std::string dir = state_ + "/sessions/" + session["session"].get<std::string>();
    // Back to attract; the drawing and annotations are kept for a retry.
    EXPECT_NE(read_file(dir + "/autosave.json").find("\"state\": \"attract\""), std::string::npos);
    EXPECT_TRUE(fs::exists(dir + "/drawing.png"));
  }
  EXPECT_TRUE(peer_->documents().empty());
}

// What a daemon killed mid-session leaves behind: a session folder with a built model.
std::string leave_session(const std::string& state_dir, const std::string& work,
                          const std::string& state) {
  const std::string id = "0123456789abcdef0123456789abcdef";
  const std::string dir = state_dir + "/sessions/" + id;
  fs::create_directories(dir + "/build");
  fs::copy_file(work + "/drawing.png", dir + "/drawing.png");
  fs::copy_file(cs::testing::kiosk_data("cube.3mf"), dir + "/build/creature.3mf");
  std::ofstream(dir + "/autosave.json")
      << R"({"format":"creatureshop.session","version":1,"id":")" << id << R"(","state":")" << state
      << R"(","created":1,"updated":)" << std::time(nullptr)
      << R"(,"claim_code":"","job_id":null})";
  return id;
}

// Killed on the preview screen: the next session resumes on preview (nothing is printed that
// the child did not ask for); the child presses print there.
TEST_F(KioskDaemon, RestartResumesASessionLeftInPreview) {
  start_printer();
  const std::string id = leave_session(state_, work_, "preview");
  std::ofstream(work_ + "/s.touch") << "0 expect preview\n0 press print\n0 wait ticket\n"
                                       "50 press done\n";
  auto args = simulate_args(1);
  args.insert(args.end(), {"--touch-script", work_ + "/s.touch"});
  auto run = cs::testing::run_process(args, 60);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  auto r = report();
  EXPECT_NE(r["restore"].get<std::string>().find("from preview, resumed on preview"),
            std::string::npos)
      << r["restore"];
  ASSERT_EQ(r["sessions"].size(), 1u);
  EXPECT_EQ(r["sessions"][0]["session"], id);
  EXPECT_EQ(r["sessions"][0]["screens"].get<std::vector<std::string>>(),
            (std::vector<std::string>{"preview", "print", "ticket", "attract"}));
  ASSERT_EQ(r["jobs"].size(), 1u);
  EXPECT_EQ(r["jobs"][0]["session"], id);
  EXPECT_EQ(r["jobs"][0]["state"], "done");
  EXPECT_TRUE(fs::exists(state_ + "/sessions/" + id + "/ticket.json"));
  // A second restart finds nothing left to do and prints nothing more.
  run = cs::testing::run_process(simulate_args(0), 60);
  EXPECT_EQ(report()["restore"], "");
  EXPECT_EQ(report()["jobs"].size(), 1u);
  EXPECT_EQ(complete_copies(cs::testing::kiosk_data("cube.3mf")), 1);
}

// Killed after the child pressed print but before the job was queued: the restart queues it
// (once) without waiting for anyone.
TEST_F(KioskDaemon, RestartQueuesASessionLeftOnPrintOnce) {
  start_printer();
  const std::string id = leave_session(state_, work_, "print");
  auto run = cs::testing::run_process(simulate_args(0), 60);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  auto r = report();
  EXPECT_NE(r["restore"].get<std::string>().find("from print, job 1"), std::string::npos)
      << r["restore"];
  ASSERT_EQ(r["jobs"].size(), 1u);
  EXPECT_EQ(r["jobs"][0]["state"], "done");
  run = cs::testing::run_process(simulate_args(0), 60);
  EXPECT_EQ(report()["jobs"].size(), 1u);
  EXPECT_EQ(complete_copies(cs::testing::kiosk_data("cube.3mf")), 1);
}

// SIGKILL when the job reaches each state, then restart: one print, never two.
class KioskKill : public KioskDaemon, public ::testing::WithParamInterface<JobState> {};

TEST_P(KioskKill, RestartRestoresTheQueueAndPrintsOnce) {
  const JobState target = GetParam();
  start_printer("sleep 1");
  const std::string log = work_ + "/first.log";
  // A slow USB link (60 ms per bulk transfer) so that `sending` lasts long enough to hit.
  const int pid = cs::testing::start_process(simulate_args(1, ",delay_ms=60"), log);
  ASSERT_GT(pid, 0);
  bool reached = false;
  std::string last = "none";
  for (int i = 0; i < 5000 && !reached; ++i) {
    if (fs::exists(state_ + "/jobs.sqlite")) {
      std::unique_ptr<cs::printer::JobQueue> queue;
      if (auto opened = cs::printer::JobQueue::open(state_ + "/jobs.sqlite"))
        queue = std::move(opened).value();
      if (queue && queue->get(1)) {
        last = cs::printer::to_string(queue->get(1)->state);
        reached = queue->get(1)->state == target;
      }
    }
    if (!reached) std::this_thread::sleep_for(2ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_TRUE(reached) << "never saw " << to_string(target) << ", last " << last << "\n"
                       << read_file(log);
  // Restart: no new session, only what the dead daemon left.
  auto again = cs::testing::run_process(simulate_args(0), 60);
  const auto r = report();
  ASSERT_TRUE(r.is_object()) << again.output;
  ASSERT_GE(r["jobs"].size(), 1u) << again.output;
  EXPECT_EQ(r["jobs"].size(), 1u) << "the restored session was queued twice";
  const std::string state = r["jobs"][0]["state"];
  const std::string model = cs::testing::kiosk_data("cube.3mf");
  if (target == JobState::kSending) {
    EXPECT_EQ(state, "interrupted") << again.output;  // maybe half-sent: staff decide
    EXPECT_EQ(complete_copies(model), 0);
  } else {
    EXPECT_EQ(state, "done") << again.output;
    EXPECT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(complete_copies(model), 1);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryState, KioskKill,
                         ::testing::Values(JobState::kQueued, JobState::kSending, JobState::kSent,
                                           JobState::kPrinting, JobState::kDone),
                         [](const auto& param_info) {
                           return std::string(cs::printer::to_string(param_info.param));
                         });

// Staff cancel from the command line while the running kiosk holds the printer: a job being
// sent has its USB transfers cancelled and is never printed; a printing job is cancelled
// at the printer (IPP Cancel-Job).
class KioskStaffCancel : public KioskDaemon, public ::testing::WithParamInterface<JobState> {};

TEST_P(KioskStaffCancel, CancelsTheJobTheRunningKioskIsPrinting) {
  const JobState target = GetParam();
  start_printer("sleep 4");
  // 1 s per bulk OUT transfer: the send lasts seconds, long enough to cancel in the middle.
  const std::string slow = target == JobState::kSending ? ",delay_ms=1000" : "";
  const int pid = cs::testing::start_process(simulate_args(1, slow), work_ + "/daemon.log");
  ASSERT_GT(pid, 0);
  bool reached = false;
  for (int i = 0; i < 1500 && !reached; ++i) {
    if (fs::exists(state_ + "/jobs.sqlite"))
      if (auto queue = cs::printer::JobQueue::open(state_ + "/jobs.sqlite"))
        if (auto job = (*queue)->get(1)) reached = job->state == target;
    if (!reached) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(reached) << read_file(work_ + "/daemon.log");
  const auto t0 = std::chrono::steady_clock::now();
  auto cancel =
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-cancel", "1", "--wait", "20"},
                               30);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(cancel.exit_code, 0) << cancel.output;
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  EXPECT_TRUE(WIFEXITED(wstatus)) << read_file(work_ + "/daemon.log");
  auto opened = cs::printer::JobQueue::open(state_ + "/jobs.sqlite");
  ASSERT_TRUE(opened) << opened.error().message;
  const auto job = (*opened)->get(1);
  EXPECT_EQ(job->state, JobState::kCancelled) << job->message;
  std::printf("staff cancel in %s: %.2f s, \"%s\"\n", to_string(target), took_s,
              job->message.c_str());
  if (target == JobState::kSending) {
    EXPECT_LT(took_s, 1.9) << "the send was not cut short";
    EXPECT_NE(job->message.find("while sending"), std::string::npos) << job->message;
    EXPECT_EQ(complete_copies(cs::testing::kiosk_data("cube.3mf")), 0);
  } else {
    ASSERT_GT(job->printer_job_id, 0);
    auto driver = cs::printer::make_ipp_driver(
        std::make_shared<cs::printer::TcpIppTransport>("127.0.0.1", peer_->port()));
    const auto status = driver->job_status(job->printer_job_id);
    ASSERT_TRUE(status) << status.error().message;
    const bool stopping = std::find(status->reasons.begin(), status->reasons.end(),
                                    "processing-to-stop-point") != status->reasons.end();
    EXPECT_TRUE(status->phase == cs::printer::JobPhase::kCanceled || stopping)
        << cs::printer::to_string(status->phase);
  }
  // Cancelled is final: a second cancel is refused, and the list shows it.
  auto again =
      cs::testing::run_process({cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf",
                                "--state-dir", state_, "--staff-cancel", "1"},
                               10);
  EXPECT_EQ(again.exit_code, 1) << again.output;
}

INSTANTIATE_TEST_SUITE_P(AtThePrinter, KioskStaffCancel,
                         ::testing::Values(JobState::kSending, JobState::kPrinting),
                         [](const auto& param_info) {
                           return std::string(cs::printer::to_string(param_info.param));
                         });

TEST_F(KioskDaemon, SoakSessionsBackToBackDoNotGrowMemoryOrDescriptors) {
  const char* env = std::getenv("CS_SOAK_SESSIONS");
  const int sessions = env ? std::max(3, std::atoi(env)) : 20;
  start_printer();
  auto run = cs::testing::run_process(simulate_args(sessions), 30 + sessions * 5);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto r = report();
  ASSERT_EQ(static_cast<int>(r["sessions"].size()), sessions);
  for (const auto& s : r["sessions"]) EXPECT_EQ(s["job_state"], "done");
  EXPECT_EQ(complete_copies(cs::testing::kiosk_data("cube.3mf")), sessions);
  // Steady state from the second session on: descriptors exactly flat, memory within 2 MiB.
  const auto& second = r["sessions"][1];
  const auto& last = r["sessions"][sessions - 1];
  EXPECT_EQ(last["open_fds"].get<int>(), second["open_fds"].get<int>());
  EXPECT_LT(last["rss_kib"].get<long>() - second["rss_kib"].get<long>(), 2048)
      << "rss " << second["rss_kib"] << " -> " << last["rss_kib"] << " KiB";
  std::printf("soak: %d sessions, rss %ld -> %ld KiB, fds %d -> %d\n", sessions,
              second["rss_kib"].get<long>(), last["rss_kib"].get<long>(),
              second["open_fds"].get<int>(), last["open_fds"].get<int>());
}

TEST_F(KioskDaemon, NotifiesReadyStatusAndWatchdogAtHalfTheInterval) {
  start_printer();
  const std::string sock = work_ + "/notify.sock";
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  timeval tv{0, 100000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const int pid = cs::testing::start_process(
      {cs::testing::kiosk_binary(), "--config", work_ + "/kiosk.conf", "--state-dir", state_,
       "--printer-peer", "127.0.0.1:" + std::to_string(peer_->port())},
      work_ + "/daemon.log", {"NOTIFY_SOCKET=" + sock, "WATCHDOG_USEC=400000"});
  ASSERT_GT(pid, 0);
  bool ready = false, status = false;
  std::vector<std::chrono::steady_clock::time_point> pings;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < end) {
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    if (n <= 0) continue;
    const std::string msg(buf, static_cast<std::size_t>(n));
    ready |= msg.find("READY=1") != std::string::npos;
    status |= msg.find("STATUS=") != std::string::npos;
    if (msg.find("WATCHDOG=1") != std::string::npos)
      pings.push_back(std::chrono::steady_clock::now());
  }
  ::kill(pid, SIGTERM);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  ::close(fd);
  EXPECT_TRUE(ready);
  EXPECT_TRUE(status);
  ASSERT_GE(pings.size(), 4u);
  std::vector<double> gaps;
  for (std::size_t i = 1; i < pings.size(); ++i)
    gaps.push_back(std::chrono::duration<double, std::milli>(pings[i] - pings[i - 1]).count());
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2];
  std::printf("watchdog: %zu pings, median gap %.1f ms (WATCHDOG_USEC=400000)\n", pings.size(),
              median);
  EXPECT_NEAR(median, 200.0, 60.0) << "WATCHDOG=1 should come every WatchdogSec/2";
  EXPECT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) << read_file(work_ + "/daemon.log");
}

}  // namespace
