// Slicing in the pipeline worker (printer.driver = marlin): a built model is painted in the
// loaded filaments and sliced with PrusaSlicer and the shipped profile; the slicer's
// estimates go to slice.json, the job queue and the claim ticket. A hanging or failing slicer
// ends the build with a message, never a hang. The stand-in `creatureshop` copies a generated
// textured toy (tests/pipeline/print/generated_toy.h) into the build folder. The real-slicer
// test skips when prusa-slicer is not installed (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/pipeline_worker.h"
#include "pipeline/export/write_textured_obj.h"
#include "printer_link/job_queue.h"
#include "tests/pipeline/print/generated_toy.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::kiosk;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const std::string kProfile =
    std::string(CS_SOURCE_DIR) + "/printer_link/profiles/creatureshop_marlin_mmu5.ini";

bool have_prusa_slicer() { return ::access("/usr/bin/prusa-slicer", X_OK) == 0; }

std::vector<FilamentColour> toy_filament_colours() {
  std::vector<FilamentColour> out;
  for (const cs::Filament& f : cs::testing::toy_filaments()) out.push_back({f.name, f.srgb});
  return out;
}

class FilamentWorker : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cs::testing::make_temp_dir("filament_worker");
    fs::create_directories(dir_ + "/model");
    const cs::TexturedMesh toy = cs::testing::make_toy_cube(8, 64);
    ASSERT_EQ(cs::write_textured_obj(toy, {}, dir_ + "/model/creature.obj"), "");
    ASSERT_TRUE(fs::exists(dir_ + "/model/creature_texture.png"));
  }
  void TearDown() override { cs::testing::remove_tree(dir_); }

  // A stand-in `creatureshop build` that "builds" the toy: copies it into --out ($7).
  BuildRequest request(const std::string& slicer_body = {}) {
    const std::string cmd = dir_ + "/creatureshop";
    std::ofstream(cmd) << "#!/bin/sh\ncp " << dir_ << "/model/* \"$7/\"\n"
                       << "echo solid > \"$7/creature.3mf\"\nexit 0\n";
    fs::permissions(cmd, fs::perms::owner_all);
    BuildRequest r;
    r.command = cmd;
    r.drawing = dir_ + "/drawing.png";
    r.annotations = dir_ + "/annotations.json";
    r.out_dir = dir_ + "/build";
    r.log_path = dir_ + "/build.log";
    r.timeout = 5000ms;
    r.print_height_mm = 20;
    FilamentSliceRequest f;
    f.filaments = toy_filament_colours();
    f.profile_ini = kProfile;
    f.paint_timeout = 60s;
    f.slice_timeout = 120s;
    if (!slicer_body.empty()) {
      f.slicer = dir_ + "/fake_slicer.sh";
      std::ofstream(f.slicer) << "#!/bin/sh\n" << slicer_body << "\n";
      fs::permissions(f.slicer, fs::perms::owner_all);
    }
    r.filament = f;
    return r;
  }
  std::string dir_;
};

TEST_F(FilamentWorker, ASlicedJobHasItsEstimatesInTheQueueAndOnTheTicket) {
  if (!have_prusa_slicer()) GTEST_SKIP() << "prusa-slicer is not installed";
  int waits = 0;
  BuildRequest r = request();
  r.on_wait = [&] { ++waits; };
  const BuildResult built = run_build(r);
  ASSERT_EQ(built.outcome, BuildResult::kBuilt) << built.stage << ": " << built.message << "\n"
                                                << cs::testing::read_file(r.out_dir + "/slice.log");
  ASSERT_TRUE(built.slice.has_value());
  const SliceEstimate& est = *built.slice;
  EXPECT_GT(est.print_time_s, 60);  // a 20 mm cube in four colours: minutes, not seconds
  EXPECT_LT(est.print_time_s, 24 * 3600);
  EXPECT_GT(est.filament_g, 0.5);
  EXPECT_GT(est.filament_mm, 100);
  EXPECT_GT(est.tool_changes, 0);  // painted in several filaments
  EXPECT_EQ(est.gcode_path, r.out_dir + "/creature.gcode");
  EXPECT_TRUE(fs::exists(r.out_dir + "/painted.3mf"));
  EXPECT_GT(fs::file_size(est.gcode_path), 10000u);
  EXPECT_GT(waits, 0);  // the watchdog heartbeat kept coming while painting and slicing
  const std::string paint_log = cs::testing::read_file(r.out_dir + "/paint.log");
  EXPECT_NE(paint_log.find("Delta E"), std::string::npos) << paint_log;

  // slice.json reads back as the result said.
  std::string error;
  const auto stored = read_slice_estimate(r.out_dir, &error);
  ASSERT_TRUE(stored) << error;
  EXPECT_DOUBLE_EQ(stored->print_time_s, est.print_time_s);
  EXPECT_DOUBLE_EQ(stored->filament_g, est.filament_g);
  EXPECT_EQ(stored->gcode_path, est.gcode_path);

  // Into the queue, behind one job without estimates (an IPP job: minutes_per_job).
  auto queue = cs::printer::JobQueue::open(dir_ + "/jobs.sqlite", &error);
  ASSERT_NE(queue, nullptr) << error;
  std::ofstream(dir_ + "/other.3mf") << "other";
  ASSERT_FALSE(queue->enqueue("earlier", "AAA-AAA", dir_ + "/other.3mf"));
  const cs::printer::QueueResult q = queue->enqueue("session", "K7Q-4M2", est.gcode_path);
  ASSERT_FALSE(q) << q.message;
  ASSERT_FALSE(queue->set_estimates(q.job_id, est.print_time_s, est.filament_g, est.filament_mm));
  EXPECT_DOUBLE_EQ(queue->get(q.job_id)->estimated_print_s, est.print_time_s);

  ClaimTicket ticket;
  const int64_t now = 1'800'000'000;
  ASSERT_TRUE(make_claim_ticket(*queue, q.job_id, now, 120, &ticket));
  EXPECT_EQ(ticket.code, "K7Q-4M2");
  EXPECT_EQ(ticket.jobs_ahead, 1);
  EXPECT_EQ(ticket.print_time_s, static_cast<int64_t>(std::ceil(est.print_time_s)));
  EXPECT_EQ(ticket.ready_at, now + 120 * 60 + ticket.print_time_s);  // not 2 x 120 min
  EXPECT_NE(ticket.ready_at, expected_ready_time(now, 1, 120));
  ASSERT_TRUE(write_claim_ticket(dir_, ticket, dir_ + "/model/creature_texture.png", &error))
      << error;
  const auto json = nlohmann::json::parse(cs::testing::read_file(dir_ + "/ticket.json"));
  EXPECT_EQ(json["ready_at"].get<int64_t>(), ticket.ready_at);
  EXPECT_EQ(json["estimated_print_s"].get<int64_t>(), ticket.print_time_s);
  EXPECT_NEAR(json["filament_g"].get<double>(), est.filament_g, 1e-9);
}

TEST_F(FilamentWorker, AHangingSlicerIsKilledAtTheLimitAndTheBuildFails) {
  BuildRequest r = request("sleep 30 &\nwait");
  r.filament->slice_timeout = 500ms;
  const auto start = std::chrono::steady_clock::now();
  const BuildResult res = run_build(r);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 20s);  // painting included
  EXPECT_EQ(res.outcome, BuildResult::kTimedOut);
  EXPECT_EQ(res.stage, "slice");
  EXPECT_NE(res.message.find("slicing timed out"), std::string::npos) << res.message;
  EXPECT_FALSE(res.slice.has_value());
  EXPECT_TRUE(fs::exists(r.out_dir + "/painted.3mf"));  // painting did finish
  EXPECT_FALSE(fs::exists(r.out_dir + "/creature.gcode"));
  EXPECT_FALSE(fs::exists(r.out_dir + "/slice.json"));
  std::string error;
  EXPECT_FALSE(read_slice_estimate(r.out_dir, &error));
  EXPECT_NE(error.find("no slice.json"), std::string::npos);
}

TEST_F(FilamentWorker, AFailingSlicerOrABadModelIsAClearError) {
  BuildResult res =
      run_build(request("echo 'Error: no extrusions in the first layer' >&2\nexit 1"));
  EXPECT_EQ(res.outcome, BuildResult::kFailed);
  EXPECT_EQ(res.stage, "slice");
  EXPECT_NE(res.message.find("slicing failed"), std::string::npos) << res.message;

  // A slicer that exits 0 without G-code.
  res = run_build(request("exit 0"));
  EXPECT_NE(res.outcome, BuildResult::kBuilt);
  EXPECT_EQ(res.stage, "slice");

  // The build wrote no textured OBJ: the paint stage says so, the slicer never runs.
  BuildRequest r = request("touch " + dir_ + "/slicer_ran\nexit 1");
  fs::remove(dir_ + "/model/creature.obj");
  fs::remove_all(r.out_dir);  // as the kiosk does before every build
  res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kFailed);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_NE(res.message.find("cannot read creature.obj"), std::string::npos) << res.message;
  EXPECT_FALSE(fs::exists(dir_ + "/slicer_ran"));
}

TEST_F(FilamentWorker, AModelTooLargeForThePaintLimitFailsCleanly) {
  BuildRequest r = request("exit 1");
  r.filament->paint_address_space_bytes = std::uint64_t(64) << 20;  // 64 MiB: OpenCV alone
  const BuildResult res = run_build(r);
  EXPECT_NE(res.outcome, BuildResult::kBuilt);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_FALSE(res.message.empty());
}

TEST(FilamentConfig, FilamentListsParse) {
  std::vector<FilamentColour> f;
  ASSERT_TRUE(parse_filament_list("white:#f4f4f4, red : #C0282D,black:#000000", &f));
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1].name, "red");
  EXPECT_EQ(f[1].srgb, (std::array<std::uint8_t, 3>{0xc0, 0x28, 0x2d}));
  const auto before = f;
  EXPECT_FALSE(parse_filament_list("white:#f4f4f4", &f));  // one is not multi-material
  EXPECT_FALSE(
      parse_filament_list("a:#000000,b:#000000,c:#000000,d:#000000,e:#000000,f:#000000", &f));
  EXPECT_FALSE(parse_filament_list("white:f4f4f, red:#c0282d", &f));
  EXPECT_FALSE(parse_filament_list("white:#-4f4f4, red:#c0282d", &f));
  EXPECT_FALSE(parse_filament_list("white:#f4f4g4, red:#c0282d", &f));
  EXPECT_FALSE(parse_filament_list(":#f4f4f4, red:#c0282d", &f));
  EXPECT_EQ(f.size(), before.size());  // untouched on failure

  KioskConfig config;
  const auto problems = parse_kiosk_config(
      "printer.driver = marlin\nprint.filaments = white:ffffff, blue:1565c0  # T0, T1\n"
      "print.slicer = /opt/slicer\nprint.slicer_profile = /etc/p.ini\ntimeouts.slice_s = 90\n"
      "print.filaments = only:000000\n",
      "kiosk.conf", &config);
  EXPECT_EQ(problems.size(), 1u);  // the last line
  EXPECT_EQ(config.printer_driver, "marlin");
  ASSERT_EQ(config.print_filaments.size(), 2u);
  EXPECT_EQ(config.print_filaments[1].name, "blue");
  EXPECT_EQ(config.print_slicer, "/opt/slicer");
  EXPECT_EQ(config.print_slicer_profile, "/etc/p.ini");
  EXPECT_EQ(config.slice_timeout_s, 90);

  // What the daemon hands the worker for each driver.
  const auto request = filament_slice_request(config);
  ASSERT_TRUE(request.has_value());
  EXPECT_EQ(request->filaments.size(), 2u);
  EXPECT_EQ(request->slicer, "/opt/slicer");
  EXPECT_EQ(request->slice_timeout, 90s);
  EXPECT_EQ(print_document(config, "/s/build"), "/s/build/creature.gcode");
  KioskConfig ipp;
  EXPECT_FALSE(filament_slice_request(ipp).has_value());
  EXPECT_EQ(print_document(ipp, "/s/build"), "/s/build/creature.3mf");
}

TEST_F(FilamentWorker, NoFilamentsConfiguredIsAClearError) {
  BuildRequest r = request("exit 1");
  r.filament->filaments.clear();  // printer.driver = marlin without print.filaments
  const BuildResult res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kFailed);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_NE(res.message.find("quantisation"), std::string::npos) << res.message;
}

}  // namespace
