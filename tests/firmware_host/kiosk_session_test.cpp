// The Kiosk class in process, driven by a fake SessionUi: what it hands the UI (SessionView
// on every screen change) and what it takes from it (annotations made on screen, checked
// against the drawing before anything is built).
#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <regex>

#include "firmware_host/kiosk.h"
#include "firmware_host/kiosk_config.h"
#include "pipeline/io/annotations.h"
#include "tests/doubles/session_ui_doubles.h"
#include "tests/firmware_host/kiosk_test_util.h"
#include "tests/printer_link/ipp_test_printer.h"

namespace cs::kiosk {
namespace {

namespace fs = std::filesystem;

class KioskSession : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = cs::testing::make_temp_dir("kiosk-session");
    ASSERT_TRUE(cs::testing::write_test_drawing(work_ + "/drawing.png", 600, 424));
    const std::string stand_in = work_ + "/stand-in";
    cs::testing::write_stand_in_build(stand_in);
    config_.state_dir = work_ + "/state";
    config_.pipeline_command = stand_in;
    config_.printer_backend = "fake";  // no printer behind it: jobs wait, queued
    config_.print_daily_cap = 0;
  }
  void TearDown() override { cs::testing::remove_tree(work_); }

  // A rectangle part on the 600 x 424 drawing.
  static Annotations rectangle(int width, int height) {
    Annotations a;
    a.width = width;
    a.height = height;
    PartAnnotation body;
    body.name = "body";
    body.outline = {Point2(200, 140), Point2(400, 140), Point2(400, 280), Point2(200, 280)};
    a.parts.push_back(body);
    return a;
  }

  // A child's whole session on `kiosk`: photo, the rectangle, Make it, Print, Done.
  SessionOutcome child_session(Kiosk& kiosk) {
    cs::testing::ScriptedSessionUi child;
    child.annotations = rectangle(600, 424);
    child.actions = {UiAction::kTouch, UiAction::kShutter, UiAction::kMakeIt, UiAction::kPrint,
                     UiAction::kDone};
    return kiosk.run_session(child, {work_ + "/drawing.png", ""});
  }

  std::string work_;
  KioskConfig config_;
};

TEST_F(KioskSession, AnnotationsThatDoNotFitTheDrawingKeepTheChildOnAnnotate) {
  Kiosk kiosk(config_, make_kiosk_deps(config_));
  std::string error;
  ASSERT_TRUE(kiosk.start(&error)) << error;
  cs::testing::ScriptedSessionUi ui;
  ui.annotations = rectangle(1754, 1240);  // made for another drawing's size
  ui.actions = {UiAction::kTouch, UiAction::kShutter, UiAction::kMakeIt};
  const SessionOutcome out = kiosk.run_session(ui, {work_ + "/drawing.png", ""});
  kiosk.stop();
  ASSERT_EQ(ui.shown().size(), 5u);
  EXPECT_EQ(ui.shown()[2].first, SessionState::kAnnotate);
  EXPECT_EQ(ui.shown()[3].first, SessionState::kAnnotate);
  EXPECT_EQ(ui.shown()[3].second.rfind("Those marks do not make a creature yet: ", 0), 0u)
      << ui.shown()[3].second;
  EXPECT_EQ(ui.shown()[4].first, SessionState::kAttract);  // the UI ended
  const std::string dir = config_.state_dir + "/sessions/" + out.session_id;
  EXPECT_FALSE(fs::exists(dir + "/annotations.json"));
  EXPECT_FALSE(fs::exists(dir + "/build"));
}

TEST_F(KioskSession, EveryScreenGetsItsViewAndTheUisAnnotationsAreBuilt) {
  Kiosk kiosk(config_, make_kiosk_deps(config_));
  std::string error;
  ASSERT_TRUE(kiosk.start(&error)) << error;
  cs::testing::ScriptedSessionUi ui;
  ui.annotations = rectangle(600, 424);
  ui.actions = {UiAction::kTouch, UiAction::kShutter, UiAction::kMakeIt, UiAction::kPrint,
                UiAction::kDone};
  const SessionOutcome out = kiosk.run_session(ui, {work_ + "/drawing.png", ""});
  kiosk.stop();
  EXPECT_TRUE(out.queued);
  std::vector<SessionState> states;
  for (const auto& s : ui.shown()) states.push_back(s.first);
  using S = SessionState;
  EXPECT_EQ(states, (std::vector<S>{S::kAttract, S::kCapture, S::kAnnotate, S::kBuild, S::kPreview,
                                    S::kPrint, S::kTicket, S::kAttract}));
  EXPECT_EQ(ui.views_set(), static_cast<int>(ui.shown().size()));  // set_view before every show
  const fs::path dir = fs::absolute(config_.state_dir + "/sessions/" + out.session_id);
  EXPECT_TRUE(ui.views()[0].session_dir.empty());  // attract: no session yet
  EXPECT_EQ(ui.views()[1].session_dir, dir);
  EXPECT_TRUE(ui.views()[1].drawing.empty());  // capture: no drawing yet
  EXPECT_EQ(ui.views()[2].drawing, dir / "drawing.png");
  EXPECT_TRUE(ui.views()[2].annotations.empty());
  EXPECT_EQ(ui.views()[4].annotations, dir / "annotations.json");  // preview: resume from it
  EXPECT_EQ(cs::testing::read_file(dir / "annotations.json"),
            write_annotations(rectangle(600, 424)));
  const SessionView ticket = ui.views()[6];
  EXPECT_EQ(ticket.claim_code, out.claim_code);
  EXPECT_EQ(ticket.ticket_qr, dir / "ticket_qr.png");
  EXPECT_TRUE(std::regex_match(ticket.ready_time, std::regex("[0-2][0-9]:[0-5][0-9]")))
      << ticket.ready_time;
  EXPECT_TRUE(ui.views()[7].session_dir.empty());  // attract after done: the session ended
}

// The staff screen's view lists the jobs, newest first, and follows a command's effect.
TEST_F(KioskSession, TheStaffScreenListsTheJobsNewestFirst) {
  config_.staff_pin_hash = hash_staff_pin("4711");
  Kiosk kiosk(config_, make_kiosk_deps(config_));
  std::string error;
  ASSERT_TRUE(kiosk.start(&error)) << error;
  const SessionOutcome out = child_session(kiosk);
  ASSERT_TRUE(out.queued);  // no printer behind the fake backend: the job waits
  cs::testing::ScriptedSessionUi staff;
  staff.pin = "4711";
  staff.actions = {UiAction::kStaffPin, UiAction::kStaffCommand, UiAction::kStaffCommand};
  staff.commands = {{StaffCommand::Verb::kReprint, out.job_id}, {StaffCommand::Verb::kExit, 0}};
  kiosk.run_session(staff, {work_ + "/drawing.png", ""});
  kiosk.stop();
  ASSERT_GE(staff.shown().size(), 3u);
  EXPECT_EQ(staff.shown()[1].first, SessionState::kStaff);
  const std::string code = out.claim_code;
  EXPECT_EQ(staff.views()[1].staff_jobs, (std::vector<std::string>{"1 " + code + " queued"}));
  ASSERT_EQ(staff.views()[1].staff_job_toys.size(), 1u);
  EXPECT_FALSE(staff.views()[1].staff_job_toys[0].known());  // the stand-in wrote no report.json
  EXPECT_EQ(staff.shown()[2].first, SessionState::kStaff);
  // Reprinting a job that is still queued is refused by the queue's rules; the line says so.
  EXPECT_EQ(staff.shown()[2].second, "job 1: job is still active; cancel it first");
  EXPECT_EQ(staff.views()[2].staff_jobs, staff.views()[1].staff_jobs);  // nothing changed
  EXPECT_EQ(staff.shown().back().first, SessionState::kAttract);
}

// The build is made for the configured printer profile, and what it found about the toy
// (report.json's print block) is stored with the job and handed to the staff screen.
TEST_F(KioskSession, TheToysChecksGoWithTheJobToTheStaffScreen) {
  fs::create_directories(work_ + "/model");
  std::ofstream(work_ + "/model/report.json") << R"({"format": "creatureshop.report", "version": 1,
      "print": {"printer": "binder-jet", "up": [0, 1, 0], "height_mm": 80.0,
                "base": {"cut_mm": 0.8, "contact_area_mm2": 910.0, "plinth": true},
                "rest_tilt_deg": 0.4, "tipping_angle_deg": 12.5, "small_parts": ["ear_left"]}})";
  cs::testing::write_stand_in_build(work_ + "/stand-in", work_ + "/model/*");
  cs::testing::write_shell_script(
      work_ + "/recording",
      "echo \"$@\" > '" + work_ + "/args'\nexec '" + work_ + "/stand-in' \"$@\"");
  config_.pipeline_command = work_ + "/recording";
  config_.print_profile = PrinterProfile::kBinderJet;
  config_.print_colour_boost = 0.2;
  config_.staff_pin_hash = hash_staff_pin("4711");
  Kiosk kiosk(config_, make_kiosk_deps(config_));
  std::string error;
  ASSERT_TRUE(kiosk.start(&error)) << error;
  const SessionOutcome out = child_session(kiosk);
  ASSERT_TRUE(out.queued) << out.message;
  EXPECT_NE(
      cs::testing::read_file(work_ + "/args").find(" --printer binder-jet --colour-boost 0.2 "),
      std::string::npos)
      << cs::testing::read_file(work_ + "/args");
  const auto job = kiosk.job(out.job_id);
  ASSERT_TRUE(job);
  EXPECT_DOUBLE_EQ(job->toy.tipping_angle_deg, 12.5);
  EXPECT_EQ(job->toy.small_parts, (std::vector<std::string>{"ear_left"}));
  EXPECT_TRUE(job->toy.plinth);
  cs::testing::ScriptedSessionUi staff;
  staff.pin = "4711";
  staff.actions = {UiAction::kStaffPin, UiAction::kStaffCommand};
  staff.commands = {{StaffCommand::Verb::kExit, 0}};
  kiosk.run_session(staff, {work_ + "/drawing.png", ""});
  kiosk.stop();
  ASSERT_GE(staff.views().size(), 2u);
  ASSERT_EQ(staff.shown()[1].first, SessionState::kStaff);
  ASSERT_EQ(staff.views()[1].staff_job_toys.size(), 1u);
  const printer::ToyChecks shown = staff.views()[1].staff_job_toys[0];
  EXPECT_DOUBLE_EQ(shown.tipping_angle_deg, 12.5);
  EXPECT_EQ(shown.small_parts, (std::vector<std::string>{"ear_left"}));
  EXPECT_TRUE(shown.plinth);
}

}  // namespace
}  // namespace cs::kiosk
