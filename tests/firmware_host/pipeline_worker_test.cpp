#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "firmware_host/pipeline_worker.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::kiosk;
using namespace std::chrono_literals;

namespace {

class WorkerTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = cs::testing::make_temp_dir("worker"); }
  void TearDown() override { cs::testing::remove_tree(dir_); }
  // A stand-in `creatureshop` whose behaviour is the script body; it gets the CLI arguments.
  BuildRequest request(const std::string& body) {
    const std::string cmd = dir_ + "/creatureshop";
    std::ofstream(cmd) << "#!/bin/sh\n" << body << "\n";
    std::filesystem::permissions(cmd, std::filesystem::perms::owner_all);
    BuildRequest r;
    r.command = cmd;
    r.drawing = dir_ + "/drawing.png";
    r.annotations = dir_ + "/annotations.json";
    r.out_dir = dir_ + "/build";
    r.log_path = dir_ + "/build.log";
    r.timeout = 5000ms;
    return r;
  }
  std::string dir_;
};

TEST_F(WorkerTest, SuccessNeedsTheModelAndGetsTheContractArguments) {
  // $7 is the --out folder (cli.md argument order: build --image D --annotations A --out O).
  BuildRequest r = request("echo \"$@\" >&2\necho solid > \"$7/creature.3mf\"\nexit 0");
  r.print_height_mm = 65;
  int waits = 0;
  r.on_wait = [&] { ++waits; };
  BuildResult res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kBuilt) << res.message;
  EXPECT_TRUE(std::filesystem::exists(r.out_dir + "/creature.3mf"));
  const std::string log = cs::testing::read_file(r.log_path);
  EXPECT_NE(log.find("build --image " + r.drawing + " --annotations " + r.annotations + " --out " +
                     r.out_dir + " --print-height-mm 65"),
            std::string::npos)
      << log;
  EXPECT_GE(waits, 0);
}

// --printer from the kiosk's print profile (print.profile, else the driver's); the ICC profile
// and the colour boost only for a full-colour printer, and only when configured.
TEST_F(WorkerTest, ThePrinterProfileGoesToTheBuild) {
  KioskConfig config;  // printer.driver = ipp, no print.profile: polyjet
  BuildRequest r = request("echo \"$@\" >&2\necho solid > \"$7/creature.3mf\"\nexit 0");
  r.print = print_profile_request(config);
  EXPECT_EQ(r.print.printer, cs::PrinterProfile::kPolyjet);
  r.print_height_mm = 65;
  r.threads = 3;
  ASSERT_EQ(run_build(r).outcome, BuildResult::kBuilt);
  std::string log = cs::testing::read_file(r.log_path);
  EXPECT_NE(log.find(" --print-height-mm 65 --printer polyjet --threads 3 --quiet"),
            std::string::npos)
      << log;

  config.print_icc_profile = "/etc/creatureshop/sandstone.icc";
  config.print_colour_boost = 0.3;
  config.print_profile = cs::PrinterProfile::kBinderJet;
  r.print = print_profile_request(config);
  ASSERT_EQ(run_build(r).outcome, BuildResult::kBuilt);
  log = cs::testing::read_file(r.log_path);
  EXPECT_NE(log.find(" --printer binder-jet --icc-profile /etc/creatureshop/sandstone.icc "
                     "--colour-boost 0.3 --threads 3"),
            std::string::npos)
      << log;

  // FDM (a filament printer's default): filament matching, no ICC step.
  config.print_profile.reset();
  config.printer_driver = "marlin";
  r.print = print_profile_request(config);
  const std::vector<std::string> args = build_arguments(r);
  ASSERT_GE(args.size(), 2u);
  EXPECT_EQ(args[0], r.command);
  EXPECT_EQ(args[1], "build");
  EXPECT_EQ(args[7], r.out_dir);  // $7 stays --out's value (the stand-ins rely on it)
  const auto printer = std::find(args.begin(), args.end(), "--printer");
  ASSERT_NE(printer, args.end());
  ASSERT_NE(printer + 1, args.end());
  EXPECT_EQ(printer[1], "fdm");
  EXPECT_EQ(std::find(args.begin(), args.end(), "--icc-profile"), args.end());
  EXPECT_EQ(std::find(args.begin(), args.end(), "--colour-boost"), args.end());
}

// report.json's print block (cli.md) as the job stores it; a build without one has none.
TEST_F(WorkerTest, TheToyChecksAreReadFromTheReportsPrintBlock) {
  std::string error;
  EXPECT_FALSE(read_toy_checks(dir_, &error));
  EXPECT_NE(error.find("no report.json"), std::string::npos) << error;
  auto report = [&](const std::string& text) {
    std::ofstream(dir_ + "/report.json") << text;
    error.clear();
    return read_toy_checks(dir_, &error);
  };
  const auto toy = report(R"({"format": "creatureshop.report", "version": 1,
    "print": {"printer": "fdm", "up": [0, 1, 0], "height_mm": 80.0,
              "base": {"cut_mm": 1.2, "contact_area_mm2": 640.0, "plinth": true},
              "rest_tilt_deg": 0.0, "tipping_angle_deg": 14.2,
              "min_wall_mm": {"before": 0.9, "after": 1.2}, "thickened_area_share": 0.03,
              "small_parts": ["ear_left", "tail"],
              "colour": {"profile": "none", "mean_dE_to_gamut": 0}}})");
  ASSERT_TRUE(toy) << error;
  EXPECT_DOUBLE_EQ(toy->tipping_angle_deg, 14.2);
  EXPECT_EQ(toy->small_parts, (std::vector<std::string>{"ear_left", "tail"}));
  EXPECT_TRUE(toy->plinth);
  const auto plain = report(R"({"print": {"tipping_angle_deg": 22, "small_parts": [],
                                         "base": {"plinth": false}}})");
  ASSERT_TRUE(plain) << error;
  EXPECT_DOUBLE_EQ(plain->tipping_angle_deg, 22);
  EXPECT_TRUE(plain->small_parts.empty());
  EXPECT_FALSE(plain->plinth);
  // Malformed: no print block, or one whose figures do not mean what the contract says.
  for (const char* bad :
       {R"({"mesh": {}})", "not json", R"({"print": {"small_parts": []}})",
        R"({"print": {"tipping_angle_deg": "14"}})", R"({"print": {"tipping_angle_deg": -3}})",
        R"({"print": {"tipping_angle_deg": 14, "small_parts": "ear_left"}})",
        R"({"print": {"tipping_angle_deg": 14, "small_parts": [""]}})",
        R"({"print": {"tipping_angle_deg": 14, "base": {"plinth": "yes"}}})"}) {
    EXPECT_FALSE(report(bad)) << bad;
    EXPECT_NE(error.find("report.json"), std::string::npos) << bad << ": " << error;
  }
}

TEST_F(WorkerTest, ExitStatusesMapToOutcomes) {
  EXPECT_EQ(run_build(request("exit 2")).outcome, BuildResult::kRejected);
  EXPECT_EQ(run_build(request("exit 1")).outcome, BuildResult::kFailed);
  EXPECT_EQ(run_build(request("exit 0")).outcome, BuildResult::kFailed);  // no model written
  BuildRequest missing = request("exit 0");
  missing.command = dir_ + "/no-such-binary";
  EXPECT_EQ(run_build(missing).outcome, BuildResult::kNotStarted);
}

TEST_F(WorkerTest, ACrashingPipelineIsReportedNotInherited) {
  BuildResult res = run_build(request("kill -SEGV $$"));
  EXPECT_EQ(res.outcome, BuildResult::kCrashed);
  EXPECT_EQ(res.signal, SIGSEGV);
  res = run_build(request("kill -ABRT $$"));
  EXPECT_EQ(res.outcome, BuildResult::kCrashed);
  EXPECT_EQ(res.signal, SIGABRT);
  // We are still here, and can build again.
  EXPECT_EQ(run_build(request("echo x > \"$7/creature.3mf\"")).outcome, BuildResult::kBuilt);
}

TEST_F(WorkerTest, AHangingPipelineIsKilledWithItsChildren) {
  BuildRequest r = request("sleep 30 &\necho $! > \"$7/../grandchild.pid\"\nwait");
  r.timeout = 300ms;
  const auto start = std::chrono::steady_clock::now();
  BuildResult res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kTimedOut);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);
  const int grandchild = std::atoi(cs::testing::read_file(dir_ + "/grandchild.pid").c_str());
  ASSERT_GT(grandchild, 0);
  bool gone = false;
  for (int i = 0; i < 50 && !gone; ++i) {
    // Dead, or a zombie waiting for its new parent to reap it.
    const std::string stat =
        cs::testing::read_file("/proc/" + std::to_string(grandchild) + "/stat");
    gone = ::kill(grandchild, 0) != 0 || stat.find(") Z") != std::string::npos;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(gone) << "the pipeline's own child survived the timeout";
}

}  // namespace
