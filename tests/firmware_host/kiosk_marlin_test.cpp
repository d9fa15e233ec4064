// The daemon's filament printer seam (printer.driver = marlin): a whole session in the Kiosk
// whose worker paints and slices the built model (the real PrusaSlicer with the shipped
// profile; the stand-in `creatureshop` copies a generated textured toy as the printable toy
// creature_print.obj), queues the G-code
// rather than the 3MF, stores the slicer's estimates with the job, times the ticket with them
// and streams the job through the filament driver, over the fake USB backend configured from
// printer.fake_options, to the simulated Marlin printer, where it ends `done`. Skips when
// prusa-slicer is not installed (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "firmware_host/claim_ticket.h"
#include "firmware_host/kiosk.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/pipeline_worker.h"
#include "pipeline/export/write_textured_obj.h"
#include "printer_link/marlin_protocol.h"
#include "printer_link/sim/marlin_simulator.h"
#include "tests/doubles/session_ui_doubles.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/firmware_host/printable_toy.h"
#include "tests/pipeline/print/generated_toy.h"
#include "tests/printer_link/ipp_test_printer.h"

namespace cs::kiosk {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(KioskMarlin, ASessionPrintsItsGcodeOnTheSimulatedMarlinPrinterWithTheSlicersEstimates) {
  if (::access("/usr/bin/prusa-slicer", X_OK) != 0) GTEST_SKIP() << "prusa-slicer not installed";
  const std::string work = cs::testing::make_temp_dir("kiosk-marlin");
  fs::create_directories(work + "/model");
  // The build's printable toy (printer millimetres, 20 mm = print.height_mm, on the plate).
  {
    const auto w =
        cs::write_textured_obj(cs::testing::toy_on_the_plate(cs::testing::make_toy_cube(8, 64), 20),
                               {}, work + "/model/creature_print.obj");
    ASSERT_TRUE(w) << w.error().message;
  }
  ASSERT_TRUE(cs::testing::write_test_drawing(work + "/drawing.png", 600, 424));
  std::ofstream(work + "/annotations.json") << "{}";  // copied as it is: the stand-in ignores it
  const std::string stand_in = work + "/creatureshop";
  cs::testing::write_stand_in_build(stand_in, work + "/model/*");

  printer::MarlinSimulator marlin;
  ASSERT_GT(marlin.port(), 0);
  KioskConfig config;
  config.state_dir = work + "/state";
  config.pipeline_command = stand_in;
  config.printer_driver = "marlin";
  config.printer_backend = "fake";
  config.printer_fake_options = "127.0.0.1:" + std::to_string(marlin.port());
  config.print_daily_cap = 0;
  config.staff_pin_hash = hash_staff_pin("4711");
  config.print_height_mm = 20;
  config.print_minutes_per_job = 120;
  for (const cs::Filament& f : cs::testing::toy_filaments())
    config.print_filaments.push_back({f.name, f.srgb});
  config.print_slicer_profile =
      cs::testing::source_path("printer_link/profiles/creatureshop_marlin_mmu5.ini");

  Kiosk kiosk(config, make_kiosk_deps(config));
  std::string error;
  ASSERT_TRUE(kiosk.start(&error)) << error;
  cs::testing::ScriptedSessionUi ui;
  ui.actions = {UiAction::kTouch, UiAction::kShutter, UiAction::kMakeIt, UiAction::kPrint,
                UiAction::kDone};
  const int64_t before = static_cast<int64_t>(std::time(nullptr));
  const SessionOutcome out =
      kiosk.run_session(ui, {work + "/drawing.png", work + "/annotations.json"});
  const int64_t after = static_cast<int64_t>(std::time(nullptr));
  const std::string dir = config.state_dir + "/sessions/" + out.session_id;
  ASSERT_TRUE(out.queued) << out.message << "\n" << cs::testing::read_file(dir + "/build.log");
  const bool idle = kiosk.wait_until_idle(120s);
  const auto job = kiosk.job(out.job_id);
  // Staff: the job's line comes with its build's filament preview.
  cs::testing::ScriptedSessionUi staff;
  staff.pin = "4711";
  staff.actions = {UiAction::kStaffPin, UiAction::kStaffCommand};  // the PIN, then exit
  kiosk.run_session(staff, {work + "/drawing.png", work + "/annotations.json"});
  kiosk.stop();
  ASSERT_GE(staff.views().size(), 2u);
  ASSERT_EQ(staff.shown()[1].first, SessionState::kStaff);
  ASSERT_EQ(staff.views()[1].staff_jobs.size(), 1u);
  ASSERT_EQ(staff.views()[1].staff_job_previews.size(), 1u);
  ASSERT_TRUE(staff.views()[1].staff_job_previews[0]);
  EXPECT_EQ(staff.views()[1].staff_job_previews[0]->image,
            fs::absolute(config.state_dir + "/sessions/" + out.session_id +
                         "/build/filament_preview.png"));

  using S = SessionState;
  std::vector<S> states;
  for (const auto& s : ui.shown()) states.push_back(s.first);
  EXPECT_EQ(states, (std::vector<S>{S::kAttract, S::kCapture, S::kAnnotate, S::kBuild, S::kPreview,
                                    S::kPrint, S::kTicket, S::kAttract}));

  // The paint stage rendered the filament preview; the preview screen was given it.
  const std::string preview_png = dir + "/build/filament_preview.png";
  ASSERT_TRUE(fs::exists(preview_png)) << cs::testing::read_file(dir + "/build/paint.log");
  EXPECT_EQ(cs::testing::read_file(preview_png).substr(0, 4), "\x89PNG");
  const std::vector<SessionView> views = ui.views();
  ASSERT_EQ(views.size(), ui.shown().size());
  ASSERT_TRUE(views[4].filament_preview);  // kPreview: the image and the filaments it uses
  EXPECT_EQ(views[4].filament_preview->image, fs::absolute(preview_png));
  EXPECT_FALSE(views[4].filament_preview->used.empty());
  EXPECT_FALSE(views[0].filament_preview);  // attract
  EXPECT_TRUE(read_filament_preview_info(dir + "/build", &error)) << error;

  // The job's document is the G-code, with the slicer's estimates stored.
  ASSERT_TRUE(job);
  EXPECT_EQ(job->model_path, dir + "/build/creature.gcode");
  const auto estimate = read_slice_estimate(dir + "/build", &error);
  ASSERT_TRUE(estimate) << error;
  EXPECT_GT(estimate->print_time_s, 60);  // a 20 mm cube in several colours: minutes
  EXPECT_DOUBLE_EQ(job->estimated_print_s, estimate->print_time_s);
  EXPECT_DOUBLE_EQ(job->filament_g, estimate->filament_g);
  EXPECT_DOUBLE_EQ(job->filament_mm, estimate->filament_mm);

  // The ticket's ready time is now + the slicer's estimate (no job ahead), not 120 minutes.
  const auto ticket = nlohmann::json::parse(cs::testing::read_file(dir + "/ticket.json"));
  const int64_t print_s = static_cast<int64_t>(std::ceil(estimate->print_time_s));
  EXPECT_EQ(ticket["estimated_print_s"].get<int64_t>(), print_s);
  EXPECT_EQ(ticket["jobs_ahead"].get<int>(), 0);
  EXPECT_GE(ticket["ready_at"].get<int64_t>(), before + print_s);
  EXPECT_LE(ticket["ready_at"].get<int64_t>(), after + print_s);
  EXPECT_NEAR(ticket["filament_g"].get<double>(), estimate->filament_g, 1e-9);

  // Streamed to the Marlin printer: it ends done, and the printer executed the whole file.
  ASSERT_TRUE(idle) << cs::printer::to_string(job->state) << " " << job->message;
  EXPECT_EQ(job->state, printer::JobState::kDone) << job->message;
  const auto sent = printer::load_gcode_file(dir + "/build/creature.gcode");
  ASSERT_TRUE(sent) << sent.error();
  EXPECT_GT(sent->commands.size(), 100u);
  EXPECT_EQ(marlin.executed(), sent->commands);
  cs::testing::remove_tree(work);
}

}  // namespace
}  // namespace cs::kiosk
