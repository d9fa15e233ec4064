#include <gtest/gtest.h>
#include <signal.h>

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
