// Slicing in the pipeline worker (printer.driver = marlin): a built model is painted in the
// loaded filaments and sliced with PrusaSlicer and the shipped profile; the slicer's
// estimates go to slice.json, the job queue and the claim ticket. A hanging or failing slicer
// ends the build with a message, never a hang. The stand-in `creatureshop` copies a generated
// textured toy (tests/pipeline/print/generated_toy.h), as the build's printable toy
// creature_print.obj (printable_toy.h: printer millimetres, 20 mm, on the plate), into the
// build folder. The real-slicer
// test skips when prusa-slicer is not installed (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/pipeline_worker.h"
#include "firmware_host/print_fit.h"
#include "pipeline/export/write_textured_obj.h"
#include "printer_link/job_queue.h"
#include "render/gles_mesh_renderer.h"
#include "tests/firmware_host/printable_toy.h"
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

// An EGL platform that does not exist: the machine without a GPU driver, for the paint child
// (forked: it inherits the environment). Restores the variable on destruction.
class NoEgl {
 public:
  NoEgl() {
    if (const char* v = std::getenv("CS_EGL_PLATFORM")) saved_ = v;
    ::setenv("CS_EGL_PLATFORM", "no-such-platform", 1);
  }
  ~NoEgl() {
    if (saved_.empty())
      ::unsetenv("CS_EGL_PLATFORM");
    else
      ::setenv("CS_EGL_PLATFORM", saved_.c_str(), 1);
  }

 private:
  std::string saved_;
};

cv::Vec3f lab_of(const cv::Vec3b& bgr) {
  cv::Mat3f px(1, 1, cv::Vec3f(bgr[0] / 255.f, bgr[1] / 255.f, bgr[2] / 255.f)), lab;
  cv::cvtColor(px, lab, cv::COLOR_BGR2Lab);
  return lab(0, 0);
}

// The filament panel of filament_preview.png, pixel by pixel: each pixel of the toy (not the
// background) is explained by the filament f and headlight shade s in [0.5, 1] (the renderer
// multiplies the colour by ambient + diffuse) that come nearest, in CIE76 Delta E.
struct PanelColours {
  int toy_pixels = 0;
  int within_tolerance = 0;          // Delta E to s * f below 6
  std::vector<int> pixels_per_tool;  // best-matching filament, of those within tolerance
};
PanelColours classify_filament_panel(const cv::Mat& image, const FilamentPreviewInfo& info,
                                     const std::vector<cs::Filament>& filaments) {
  PanelColours out;
  out.pixels_per_tool.assign(filaments.size(), 0);
  const cv::Vec3b background(info.background[2], info.background[1], info.background[0]);
  const cv::Mat panel =
      image(cv::Rect(info.panel_px, info.panel_top, info.panel_px, info.panel_px));
  for (int y = 0; y < panel.rows; ++y) {
    for (int x = 0; x < panel.cols; ++x) {
      const cv::Vec3b p = panel.at<cv::Vec3b>(y, x);
      if (cv::norm(cv::Vec3f(p) - cv::Vec3f(background)) < 12) continue;
      ++out.toy_pixels;
      double best = 1e9;
      int best_tool = -1;
      for (std::size_t k = 0; k < filaments.size(); ++k) {
        const cv::Vec3f f(filaments[k].srgb[2], filaments[k].srgb[1], filaments[k].srgb[0]);
        const double shade = std::clamp(cv::Vec3f(p).dot(f) / std::max(1.f, f.dot(f)), 0.5f, 1.f);
        const cv::Vec3f shaded = f * static_cast<float>(shade);
        const cv::Vec3b q(cv::saturate_cast<uchar>(shaded[0]), cv::saturate_cast<uchar>(shaded[1]),
                          cv::saturate_cast<uchar>(shaded[2]));
        const double delta_e = cv::norm(lab_of(p) - lab_of(q));
        if (delta_e < best) best = delta_e, best_tool = static_cast<int>(k);
      }
      if (best < 6) {
        ++out.within_tolerance;
        ++out.pixels_per_tool[best_tool];
      }
    }
  }
  return out;
}

class FilamentWorker : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cs::testing::make_temp_dir("filament_worker");
    fs::create_directories(dir_ + "/model");
    write_toy(cs::testing::toy_on_the_plate(cs::testing::make_toy_cube(8, 64), 20));
  }
  void write_toy(const cs::TexturedMesh& printable) {
    const auto w = cs::write_textured_obj(printable, {}, dir_ + "/model/creature_print.obj");
    ASSERT_TRUE(w) << w.error().message;
    ASSERT_TRUE(fs::exists(dir_ + "/model/creature_print_texture.png"));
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
  EXPECT_TRUE(built.warnings.empty()) << built.warnings.front();
  EXPECT_TRUE(fs::exists(r.out_dir + "/filament_preview.png")) << paint_log;

  // slice.json reads back as the result said.
  std::string error;
  const auto stored = read_slice_estimate(r.out_dir, &error);
  ASSERT_TRUE(stored) << error;
  EXPECT_DOUBLE_EQ(stored->print_time_s, est.print_time_s);
  EXPECT_DOUBLE_EQ(stored->filament_g, est.filament_g);
  EXPECT_EQ(stored->gcode_path, est.gcode_path);

  // Into the queue, behind one job without estimates (an IPP job: minutes_per_job).
  auto opened = cs::printer::JobQueue::open(dir_ + "/jobs.sqlite");
  ASSERT_TRUE(opened) << opened.error().message;
  const auto& queue = *opened;
  std::ofstream(dir_ + "/other.3mf") << "other";
  const auto earlier = queue->enqueue("earlier", "AAA-AAA", dir_ + "/other.3mf");
  ASSERT_TRUE(earlier && !earlier->duplicate);
  const auto q = queue->enqueue("session", "K7Q-4M2", est.gcode_path);
  ASSERT_TRUE(q && !q->duplicate) << (q ? "a duplicate" : q.error().message);
  ASSERT_TRUE(queue->set_estimates(q->job_id, est.print_time_s, est.filament_g, est.filament_mm));
  EXPECT_DOUBLE_EQ(queue->get(q->job_id)->estimated_print_s, est.print_time_s);

  ClaimTicket ticket;
  const int64_t now = 1'800'000'000;
  ASSERT_TRUE(make_claim_ticket(*queue, q->job_id, now, 120, &ticket));
  EXPECT_EQ(ticket.code, "K7Q-4M2");
  EXPECT_EQ(ticket.jobs_ahead, 1);
  EXPECT_EQ(ticket.print_time_s, static_cast<int64_t>(std::ceil(est.print_time_s)));
  EXPECT_EQ(ticket.ready_at, now + 120 * 60 + ticket.print_time_s);  // not 2 x 120 min
  EXPECT_NE(ticket.ready_at, expected_ready_time(now, 1, 120));
  ASSERT_TRUE(write_claim_ticket(dir_, ticket, dir_ + "/model/creature_print_texture.png", &error))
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

  // The build wrote no printable toy: the paint stage says so, the slicer never runs.
  BuildRequest r = request("touch " + dir_ + "/slicer_ran\nexit 1");
  fs::remove(dir_ + "/model/creature_print.obj");
  fs::remove_all(r.out_dir);  // as the kiosk does before every build
  res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kFailed);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_NE(res.message.find("cannot read creature_print.obj"), std::string::npos) << res.message;
  EXPECT_FALSE(fs::exists(dir_ + "/slicer_ran"));

  // creature.obj (the drawing frame, pixels) is not what is printed: without the printable
  // toy the stage fails even when it is there.
  {
    const auto w =
        cs::write_textured_obj(cs::testing::make_toy_cube(8, 64), {}, dir_ + "/model/creature.obj");
    ASSERT_TRUE(w) << w.error().message;
  }
  fs::remove_all(r.out_dir);
  res = run_build(r);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_NE(res.message.find("cannot read creature_print.obj"), std::string::npos) << res.message;

  // A printable toy that is not on the plate (its lowest point 10 mm up) is refused.
  cs::TexturedMesh floating = cs::testing::toy_on_the_plate(cs::testing::make_toy_cube(8, 64), 20);
  floating.mesh.V.col(2).array() += 10;
  write_toy(floating);
  fs::remove_all(r.out_dir);
  res = run_build(r);
  EXPECT_EQ(res.outcome, BuildResult::kFailed);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_NE(res.message.find("not a toy on the plate"), std::string::npos) << res.message;
  EXPECT_FALSE(fs::exists(dir_ + "/slicer_ran"));
}

// painted.3mf is the printable toy as the build made it: no print transform in the worker, so
// a toy built 24 mm high stays 24 mm whatever BuildRequest::print_height_mm says (20 here).
TEST_F(FilamentWorker, ThePaintedModelIsThePrintableToyAsItIs) {
  write_toy(cs::testing::toy_on_the_plate(cs::testing::make_toy_cube(8, 64), 24));
  BuildRequest r = request("exit 1");
  r.filament->render_preview = false;
  const BuildResult res = run_build(r);
  EXPECT_EQ(res.stage, "slice") << res.message;
  std::string error;
  const auto extent = read_model_extent(r.out_dir + "/painted.3mf", &error);
  ASSERT_TRUE(extent) << error;
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(extent->size_mm[axis], 24.0, 1e-3) << axis;
  // Millimetres as they are: the regions' areas are those of a 24 mm cube (6 x 576 mm2).
  const std::string paint_log = cs::testing::read_file(r.out_dir + "/paint.log");
  std::istringstream lines(paint_log);
  double area = 0;
  for (std::string line; std::getline(lines, line);) {
    double mm2 = 0;
    if (std::sscanf(line.c_str(), "region T%*d: %*d faces, %lf mm2", &mm2) == 1) area += mm2;
  }
  EXPECT_NEAR(area, 6 * 24.0 * 24.0, 1.0) << paint_log;
}

TEST_F(FilamentWorker, AModelTooLargeForThePaintLimitFailsCleanly) {
  BuildRequest r = request("exit 1");
  r.filament->paint_address_space_bytes = std::uint64_t(64) << 20;  // 64 MiB: OpenCV alone
  const BuildResult res = run_build(r);
  EXPECT_NE(res.outcome, BuildResult::kBuilt);
  EXPECT_EQ(res.stage, "paint");
  EXPECT_FALSE(res.message.empty());
}

// The paint stage renders filament_preview.png (EGL, llvmpipe here) after painted.3mf: the
// toy in full colour on the left, in the loaded filaments on the right, swatches below.
TEST_F(FilamentWorker, ThePaintStageRendersTheFilamentPreviewInTheLoadedColours) {
  BuildRequest r = request("exit 1");  // the preview is written before the slicer runs
  const BuildResult res = run_build(r);
  EXPECT_EQ(res.stage, "slice");
  const std::string paint_log = cs::testing::read_file(r.out_dir + "/paint.log");
  ASSERT_TRUE(res.warnings.empty()) << res.warnings.front() << "\n" << paint_log;
  const std::string png_path = r.out_dir + "/filament_preview.png";
  ASSERT_TRUE(fs::exists(png_path)) << paint_log;
  EXPECT_EQ(cs::testing::read_file(png_path).substr(0, 8), "\x89PNG\r\n\x1a\n");
  const cv::Mat image = cv::imread(png_path, cv::IMREAD_COLOR);
  // Kept in the build folder to look at.
  fs::copy_file(png_path, std::string(CS_BINARY_DIR) + "/filament_preview_toy.png",
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(image.cols, 2 * 480);
  ASSERT_EQ(image.rows, 30 + 480 + 40);  // labels, panels, swatches
  std::string error;
  const auto info = read_filament_preview_info(r.out_dir, &error);
  ASSERT_TRUE(info) << error;
  EXPECT_EQ(info->panel_px, 480);
  EXPECT_EQ(info->panel_top, 30);
  // The toy's red, blue, green and yellow regions; white is loaded but not used.
  ASSERT_EQ(info->used.size(), 4u);
  double shares = 0;
  for (const auto& s : info->used) {
    EXPECT_NE(s.name, "white");
    EXPECT_GT(s.area_share, 0.01) << s.name;
    shares += s.area_share;
  }
  EXPECT_NEAR(shares, 1.0, 1e-9);
  EXPECT_NE(paint_log.find("filament preview: 960 x 550, 4 of 5 filaments"), std::string::npos)
      << paint_log;
  EXPECT_NE(paint_log.find("VmPeak"), std::string::npos) << paint_log;

  const auto filaments = cs::testing::toy_filaments();
  const PanelColours panel = classify_filament_panel(image, *info, filaments);
  EXPECT_GT(panel.toy_pixels, 480 * 480 / 5);  // the toy fills the panel
  EXPECT_GT(panel.within_tolerance, 0.97 * panel.toy_pixels)
      << panel.within_tolerance << " of " << panel.toy_pixels;
  // red 0, blue 1, green 2, yellow 3 all show (front, right and top faces), white does not.
  for (int k = 0; k < 4; ++k)
    EXPECT_GT(panel.pixels_per_tool[k], panel.toy_pixels / 400) << filaments[k].name;
  EXPECT_LT(panel.pixels_per_tool[4], panel.toy_pixels / 200);
  // The full-colour panel is the texture: more distinct colours than five shaded filaments
  // would leave, and the toy in the same place.
  const cv::Mat left = image(cv::Rect(0, info->panel_top, info->panel_px, info->panel_px));
  const cv::Mat right =
      image(cv::Rect(info->panel_px, info->panel_top, info->panel_px, info->panel_px));
  cv::Mat diff_left, diff_right, mask_left, mask_right;
  const cv::Scalar bg(info->background[2], info->background[1], info->background[0]);
  cv::absdiff(left, bg, diff_left);
  cv::absdiff(right, bg, diff_right);
  cv::cvtColor(diff_left, mask_left, cv::COLOR_BGR2GRAY);
  cv::cvtColor(diff_right, mask_right, cv::COLOR_BGR2GRAY);
  cv::Mat silhouette_xor;
  cv::bitwise_xor(mask_left > 4, mask_right > 4, silhouette_xor);
  EXPECT_LT(cv::countNonZero(silhouette_xor), 0.02 * panel.toy_pixels);
}

// No EGL (no GPU driver, no llvmpipe): the preview is a warning in the result and in
// paint.log, the paint and the slice still go on to a sliced job.
TEST_F(FilamentWorker, WithoutEglThePreviewIsAWarningAndTheSliceIsDone) {
  if (!have_prusa_slicer()) GTEST_SKIP() << "prusa-slicer is not installed";
  const NoEgl no_egl;
  BuildRequest r = request();
  const BuildResult res = run_build(r);
  ASSERT_EQ(res.outcome, BuildResult::kBuilt) << res.stage << ": " << res.message;
  ASSERT_TRUE(res.slice.has_value());
  EXPECT_GT(res.slice->print_time_s, 60);
  EXPECT_TRUE(fs::exists(r.out_dir + "/creature.gcode"));
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("filament preview not rendered: no EGL renderer"),
            std::string::npos)
      << res.warnings[0];
  EXPECT_NE(res.warnings[0].find("no-such-platform"), std::string::npos) << res.warnings[0];
  const std::string paint_log = cs::testing::read_file(r.out_dir + "/paint.log");
  EXPECT_NE(paint_log.find("filament preview not rendered"), std::string::npos) << paint_log;
  EXPECT_NE(paint_log.find("Delta E"), std::string::npos) << paint_log;
  EXPECT_FALSE(fs::exists(r.out_dir + "/filament_preview.png"));
}

// A preview past its own time limit (a GL driver that hangs) is killed; the painting stays,
// the slicer runs, nothing half-written is left.
TEST_F(FilamentWorker, APreviewPastItsTimeLimitIsKilledAndTheSlicerStillRuns) {
  BuildRequest r = request("touch " + dir_ + "/slicer_ran\nexit 1");
  r.filament->preview_timeout = 1ms;
  const BuildResult res = run_build(r);
  EXPECT_EQ(res.stage, "slice");  // the fake slicer's failure, not the preview's
  EXPECT_TRUE(fs::exists(dir_ + "/slicer_ran"));
  EXPECT_TRUE(fs::exists(r.out_dir + "/painted.3mf"));
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("killed after 0 s"), std::string::npos) << res.warnings[0];
  EXPECT_FALSE(fs::exists(r.out_dir + "/filament_preview.png"));
  EXPECT_FALSE(fs::exists(r.out_dir + "/filament_preview.json"));
  for (const auto& entry : fs::directory_iterator(r.out_dir))
    EXPECT_NE(entry.path().filename().string().rfind(".filament_preview", 0), 0u) << entry.path();
  EXPECT_NE(cs::testing::read_file(r.out_dir + "/paint.log").find("killed after 0 s"),
            std::string::npos);
}

// The preview process inherits the paint child's address-space limit. llvmpipe needs about
// 0.9 GiB of address space on 2 cores (1.9 GiB with 32 rasteriser threads; the default limit
// is 4 GiB): under a limit the painting fits but llvmpipe does not, the preview is a warning.
TEST_F(FilamentWorker, APreviewOverTheAddressSpaceLimitIsAWarning) {
  BuildRequest r = request("touch " + dir_ + "/slicer_ran\nexit 1");
  r.filament->paint_address_space_bytes = std::uint64_t(400) << 20;
  const BuildResult res = run_build(r);
  const std::string paint_log = cs::testing::read_file(r.out_dir + "/paint.log");
  EXPECT_EQ(res.stage, "slice") << res.message << "\n" << paint_log;
  EXPECT_TRUE(fs::exists(dir_ + "/slicer_ran"));
  ASSERT_EQ(res.warnings.size(), 1u) << paint_log;
  EXPECT_NE(res.warnings[0].find("filament preview not rendered"), std::string::npos)
      << res.warnings[0];
  EXPECT_FALSE(fs::exists(r.out_dir + "/filament_preview.png"));
  // llvmpipe does not check its allocations: it crashes under the limit, and says so.
  EXPECT_NE(paint_log.find("filament preview not rendered"), std::string::npos) << paint_log;
}

// In the kiosk the touch UI holds an EGL context on its render thread when the worker forks
// the paint child. The child makes its own display and context: the preview still renders.
TEST_F(FilamentWorker, ThePreviewRendersWhileTheParentHoldsAnEglContextOnAnotherThread) {
  std::unique_ptr<cs::MeshRenderer> parent_renderer;
  std::string error;
  std::thread ui_thread([&] {
    auto created = cs::render::make_gles_mesh_renderer();
    if (!created) {
      error = created.error().message;
      return;
    }
    parent_renderer = std::move(*created);
    const cs::TexturedMesh toy = cs::testing::make_toy_cube(2, 16);
    cs::MeshCamera camera = cs::orbit_camera(toy.mesh, cv::Size(64, 64), {});
    (void)parent_renderer->render(toy, camera, {});
  });
  ui_thread.join();
  if (!parent_renderer) GTEST_SKIP() << "no EGL here: " << error;
  BuildRequest r = request("exit 1");
  r.filament->preview_timeout = 30s;
  const BuildResult res = run_build(r);
  EXPECT_TRUE(res.warnings.empty()) << res.warnings.front();
  EXPECT_TRUE(fs::exists(r.out_dir + "/filament_preview.png"));
}

TEST(FilamentPreviewInfo, AMissingOrMalformedFileIsAReason) {
  const std::string dir = cs::testing::make_temp_dir("filament_preview_info");
  std::string error;
  EXPECT_FALSE(read_filament_preview_info(dir, &error));
  EXPECT_NE(error.find("no filament_preview.json"), std::string::npos);
  std::ofstream(dir + "/filament_preview.json") << R"({"format": "creatureshop.filament_preview",
      "panel_px": 480, "panel_top": 30, "filaments": [{"name": "red", "srgb": "c0282"}]})";
  EXPECT_FALSE(read_filament_preview_info(dir, &error));
  EXPECT_NE(error.find("malformed"), std::string::npos);
  std::ofstream(dir + "/filament_preview.json") << R"({"format": "creatureshop.filament_preview",
      "panel_px": 480, "panel_top": 30, "background": "cedef0",
      "filaments": [{"name": "red", "srgb": "c0282d", "area_share": 0.25}]})";
  const auto info = read_filament_preview_info(dir, &error);
  ASSERT_TRUE(info) << error;
  ASSERT_EQ(info->used.size(), 1u);
  EXPECT_EQ(info->used[0].srgb, (std::array<std::uint8_t, 3>{0xc0, 0x28, 0x2d}));
  EXPECT_EQ(info->background, (std::array<std::uint8_t, 3>{0xce, 0xde, 0xf0}));
  EXPECT_DOUBLE_EQ(info->used[0].area_share, 0.25);
  // Fields of the wrong type or size are a reason too, never an exception (the UI thread reads
  // this file).
  for (const char* bad : {
           R"({"format": 7, "panel_px": 480, "panel_top": 30,
               "filaments": [{"name": "red", "srgb": "c0282d"}]})",
           R"({"format": "creatureshop.filament_preview", "panel_px": 2147483647,
               "panel_top": 30, "filaments": [{"name": "red", "srgb": "c0282d"}]})",
           R"({"format": "creatureshop.filament_preview", "panel_px": 4294967776,
               "panel_top": 30, "filaments": [{"name": "red", "srgb": "c0282d"}]})"}) {
    std::ofstream(dir + "/filament_preview.json") << bad;
    std::optional<FilamentPreviewInfo> refused;
    error.clear();
    EXPECT_NO_THROW(refused = read_filament_preview_info(dir, &error)) << bad;
    EXPECT_FALSE(refused) << bad;
    EXPECT_NE(error.find("malformed"), std::string::npos) << bad;
  }
  // A background that is not a string falls back to the default panel colour.
  std::ofstream(dir + "/filament_preview.json") << R"({"format": "creatureshop.filament_preview",
      "panel_px": 480, "panel_top": 30, "background": [1, 2],
      "filaments": [{"name": "red", "srgb": "c0282d"}]})";
  std::optional<FilamentPreviewInfo> fallback;
  EXPECT_NO_THROW(fallback = read_filament_preview_info(dir, &error));
  ASSERT_TRUE(fallback) << error;
  EXPECT_EQ(fallback->background, (std::array<std::uint8_t, 3>{0xf5, 0xf5, 0xf5}));
  cs::testing::remove_tree(dir);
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
