// TouchUi as the daemon drives it, on the offscreen display with scripted touches (real time):
// annotate gestures reach uilogic's controller exactly (the file equals the one the controller
// makes from the same touches, and has the parts, plane, landmark pairs, midline and twin the
// gestures made), undo restores the previous file, the editor autosaves into the session folder,
// buttons act on press and only where the screen has them, the staff gesture opens the PIN pad,
// the staff buttons name their job, the idle countdown shows before the timeout, and a failed
// `expect` ends the input with FILE:LINE.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "pipeline/io/annotations.h"
#include "pipeline/io/obj_io.h"

#include <opencv2/imgcodecs.hpp>
#include "tests/doubles/null_display.h"
#include "touch_ui/gl/touch_ui.h"
#include "ui_fixtures.h"

namespace cs::touch_ui {
namespace {

using kiosk::SessionState;
using kiosk::UiAction;
using namespace std::chrono_literals;

constexpr int kW = 960, kH = 540;

ui::ScreenConfig config() {
  ui::ScreenConfig c;
  c.width_px = kW;
  c.height_px = kH;
  return c;
}

// Builds a touch script and hands the same touches, as they are written, to a reference
// controller (so that later coordinates can follow the layout the earlier touches changed).
struct Script {
  explicit Script(ui::AnnotateController* r) : reference(r) {}
  ui::AnnotateController* reference = nullptr;
  std::string text;
  int64_t t = 0;
  void line(const std::string& s) { text += std::to_string(t) + " " + s + "\n"; }
  void touch(ui::TouchPoint::Phase phase, double x, double y, const char* word) {
    t += phase == ui::TouchPoint::Phase::kDown ? 30 : 16;
    const long ix = std::lround(x), iy = std::lround(y);
    text += std::to_string(t) + " " + word + " 0";
    if (phase != ui::TouchPoint::Phase::kUp) {
      text += " " + std::to_string(ix) + " " + std::to_string(iy);
      last = {double(ix), double(iy)};
    }
    text += "\n";
    if (reference) {
      reference->handle({phase, 0, last.x(), last.y(), t});
    }
  }
  void down(double x, double y) { touch(ui::TouchPoint::Phase::kDown, x, y, "down"); }
  void move(double x, double y) { touch(ui::TouchPoint::Phase::kMove, x, y, "move"); }
  void up() { touch(ui::TouchPoint::Phase::kUp, 0, 0, "up"); }
  void tap(const Eigen::Vector2d& p) {
    down(p.x(), p.y());
    up();
  }
  void drag(const std::vector<Eigen::Vector2d>& points) {
    down(points.front().x(), points.front().y());
    for (size_t i = 1; i < points.size(); ++i) move(points[i].x(), points[i].y());
    up();
  }
  Eigen::Vector2d centre_of(const std::string& id) const {
    const ui::Element* e = reference->layout().find(id);
    EXPECT_NE(e, nullptr) << id;
    return e ? e->rect.centre() : Eigen::Vector2d(0, 0);
  }
  Eigen::Vector2d last = Eigen::Vector2d::Zero();
};

std::vector<kiosk::TouchEvent> parse(const std::string& text) {
  auto events = kiosk::parse_touch_script(text, "session.touch");
  EXPECT_TRUE(events) << events.error().message << "\n" << text;
  return events ? *events : std::vector<kiosk::TouchEvent>{};
}

TouchUiOptions options(const std::string& script) {
  TouchUiOptions o;
  o.display_options = {kW, kH, 0};
  o.input_options.script = parse(script);
  o.input_options.script_name = "session.touch";
  o.input_options.wait_timeout = 10s;
  o.screen = config();
  o.live_model = false;
  o.staff_hold_s = 0.3;
  return o;
}

// Waits for the next action other than kNone (at most `timeout`).
UiAction next(TouchUi& ui, std::chrono::milliseconds timeout = 5000ms) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    const UiAction a = ui.next_action(100ms);
    if (a != UiAction::kNone) return a;
  }
  return UiAction::kNone;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("cs_touch_ui_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The four tools by finger on the pig's drawing: a traced outline, a dragged plane, two landmark
// pairs and a midline stroke; with `undo`, a tap on undo after the midline.
void annotate_session(Script& s, bool undo) {
  const ui::DrawingViewport vp = s.reference->viewport();
  auto at = [&](double u, double v) { return vp.to_screen({u, v}); };
  s.line("wait annotate");
  std::vector<Eigen::Vector2d> loop;
  // A finger stops short of where it began (the controller takes a stroke that ends on its
  // start as a tap).
  for (int i = 0; i <= 45; ++i) {
    const double a = 2 * 3.14159265 * i / 48;
    loop.push_back(at(250 + 185 * std::cos(a), 190 + 105 * std::sin(a)));
  }
  s.drag(loop);
  s.tap(s.centre_of("tool_plane"));
  s.drag({at(250, 190), at(270, 190), at(290, 190), at(310, 190)});
  s.tap(s.centre_of("tool_landmarks"));
  s.tap(at(200, 160));
  s.tap(at(300, 160));
  s.tap(at(190, 220));
  s.tap(at(310, 220));
  s.tap(s.centre_of("tool_midline"));
  std::vector<Eigen::Vector2d> across;
  for (int i = 0; i <= 12; ++i) across.push_back(at(70 + 360.0 * i / 12, 190));
  s.drag(across);
  if (undo) s.tap(s.centre_of("undo"));
  s.t += 200;
  s.line("press make_it");
}

// Runs the script on a TouchUi showing annotate with the pig's drawing; the annotations taken
// after make_it.
std::optional<Annotations> run_annotate(const std::string& script,
                                        const std::filesystem::path& session_dir,
                                        const std::filesystem::path& resume = {}) {
  auto ui = TouchUi::create(options(script));
  EXPECT_TRUE(ui) << ui.error().message;
  if (!ui) return std::nullopt;
  kiosk::SessionView view;
  view.session_dir = session_dir;
  view.drawing = testing::pig_drawing_path();
  view.annotations = resume;
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kAnnotate, "");
  const UiAction a = next(**ui, 30000ms);
  EXPECT_EQ(a, UiAction::kMakeIt) << kiosk::to_string(a) << " " << (*ui)->input_error();
  return (*ui)->take_annotations();
}

TEST(TouchUiTest, TheFourToolsByFingerMakeExactlyTheControllersFileAndItIsAutosaved) {
  const cv::Mat drawing = testing::pig_drawing();
  ui::AnnotateController reference(config(), drawing, drawing.cols, drawing.rows);
  Script s(&reference);
  annotate_session(s, false);
  const auto dir = fresh_dir("annotate");
  const std::optional<Annotations> taken = run_annotate(s.text, dir);
  ASSERT_TRUE(taken);
  const std::string expected = reference.editor().file_text();
  EXPECT_EQ(write_annotations(*taken), expected);
  // What the gestures made: one part with a traced outline, the dragged plane (its projected
  // normal to the right, tilted), two landmark pairs and a midline.
  ASSERT_EQ(taken->parts.size(), 1u) << expected;
  const PartAnnotation& body = taken->parts[0];
  EXPECT_GE(body.outline.size(), 8u);
  EXPECT_EQ(body.symmetry.kind, SymmetryAnnotation::Kind::kExplicit);
  EXPECT_GT(body.symmetry.direction.x(), 0.9 * body.symmetry.direction.norm());
  EXPECT_GT(body.symmetry.angle_deg, 0.0);
  EXPECT_EQ(body.landmarks.size(), 2u);
  EXPECT_GE(body.midline.size(), 2u);
  // The editor autosaved every change into the session folder.
  EXPECT_EQ(read_text(dir / "annotations.draft.json"), expected);
}

TEST(TouchUiTest, UndoOnTheScreenRestoresThePreviousFile) {
  const cv::Mat drawing = testing::pig_drawing();
  ui::AnnotateController reference(config(), drawing, drawing.cols, drawing.rows);
  Script s(&reference);
  annotate_session(s, true);
  ui::AnnotateController without(config(), drawing, drawing.cols, drawing.rows);
  Script s2(&without);
  annotate_session(s2, false);
  ASSERT_TRUE(without.editor().undo());  // the file before the midline
  const auto dir = fresh_dir("annotate_undo");
  const std::optional<Annotations> taken = run_annotate(s.text, dir);
  ASSERT_TRUE(taken);
  EXPECT_EQ(write_annotations(*taken), without.editor().file_text());
  EXPECT_EQ(write_annotations(*taken), reference.editor().file_text());
  ASSERT_EQ(taken->parts.size(), 1u);
  EXPECT_TRUE(taken->parts[0].midline.empty());
  EXPECT_EQ(taken->parts[0].landmarks.size(), 2u);
  EXPECT_EQ(read_text(dir / "annotations.draft.json"), without.editor().file_text());
}

TEST(TouchUiTest, ATwinIsMadeFromTheSelectedLegAndTheFileSaysSo) {
  const cv::Mat drawing = testing::pig_drawing();
  // Resume from the pig's head and body only; trace a front leg as a new part and twin it.
  Annotations start = testing::pig_annotations();
  start.parts.resize(2);
  const auto dir = fresh_dir("twin");
  std::ofstream(dir / "resume.json") << write_annotations(start);
  const AnnotationLoadResult resumed = load_annotations(dir / "resume.json");
  ASSERT_TRUE(resumed.ok());
  ui::AnnotateController reference(config(), drawing, drawing.cols, drawing.rows,
                                   resumed.annotations);
  Script s(&reference);
  s.line("wait annotate");
  s.tap(s.centre_of("add_part"));
  const ui::DrawingViewport vp = reference.viewport();
  std::vector<Eigen::Vector2d> leg;
  for (int i = 0; i <= 29; ++i) {
    const double a = 2 * 3.14159265 * i / 32;
    leg.push_back(vp.to_screen({385 + 28 * std::cos(a), 270 + 45 * std::sin(a)}));
  }
  s.drag(leg);
  s.tap(s.centre_of("make_twin"));
  s.t += 200;
  s.line("press make_it");
  const std::optional<Annotations> taken =
      run_annotate(s.text, fresh_dir("twin_session"), dir / "resume.json");
  ASSERT_TRUE(taken);
  EXPECT_EQ(write_annotations(*taken), reference.editor().file_text());
  ASSERT_EQ(taken->parts.size(), 4u) << write_annotations(*taken);
  EXPECT_FALSE(taken->parts[2].mirror_of);
  ASSERT_TRUE(taken->parts[3].mirror_of);
  EXPECT_EQ(*taken->parts[3].mirror_of, taken->parts[2].name);
}

// The UI's logic needs no picture: on the null display of tests/doubles the script's fingers
// still press the buttons of the screen shown, and every frame begun is ended.
TEST(TouchUiTest, RunsOnTheNullDisplayOfTheTestDoubles) {
  touch_ui::register_display_backend("null", &cs::testing::NullDisplay::create);
  std::ostringstream script;
  script << "0 wait attract\n"
         << "50 tap " << kW / 2 << " " << kH / 2 << "\n";
  TouchUiOptions o = options(script.str());
  o.display = "null";
  const int before = cs::testing::NullDisplay::frames_shown();
  auto ui = TouchUi::create(o);
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kAttract, "");
  EXPECT_EQ(next(**ui), UiAction::kTouch);
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  EXPECT_GE(cs::testing::NullDisplay::frames_shown() - before, 2);
  EXPECT_TRUE((*ui)->last_frame().empty());  // nothing to read back: nobody looks at it
}

TEST(TouchUiTest, ButtonsActOnPressOnlyWhereTheScreenHasThem) {
  // Capture: a touch where annotate's "make it" would be does nothing; the shutter acts on the
  // touch down (the finger is still on the glass when the action arrives).
  const int sx = kW / 2, sy = kH * 9 / 10;
  std::ostringstream script;
  script << "0 wait capture\n"
         << "50 tap " << kW - 20 << " " << kH - 20 << "\n"
         << "100 down 0 " << sx << " " << sy << "\n"
         << "3000 up 0\n";
  auto ui = TouchUi::create(options(script.str()));
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kCapture, "");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(next(**ui, 2500ms), UiAction::kShutter);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2500ms);
  EXPECT_EQ((*ui)->next_action(200ms), UiAction::kNone);  // nothing else was pressed
}

TEST(TouchUiTest, PrintAsksFirstNotYetKeepsThePreviewAndYesReportsPrint) {
  const ui::ScreenLayout preview = ui::screen_layout(SessionState::kPreview, config());
  const ui::ScreenLayout confirm = ui::print_confirm_layout(config());
  const Eigen::Vector2d print = preview.find("print")->rect.centre();
  const Eigen::Vector2d yes = confirm.find("print_yes")->rect.centre();
  const Eigen::Vector2d no = confirm.find("print_no")->rect.centre();
  // Where Yes is, the preview itself has no button: a tap there with the dialog shut is nothing.
  const ui::Element* under_yes = preview.hit(yes.x(), yes.y());
  ASSERT_TRUE(under_yes == nullptr || under_yes->action == UiAction::kNone);
  auto tap = [](int64_t t, const Eigen::Vector2d& c) {
    return std::to_string(t) + " tap " + std::to_string(std::lround(c.x())) + " " +
           std::to_string(std::lround(c.y())) + "\n";
  };
  // Print (a touch) opens the dialog, Not yet shuts it, a tap where Yes was does nothing; a
  // scripted `press print` opens it again and Yes prints.
  const std::string script = "0 wait preview\n" + tap(50, print) + tap(400, no) + tap(700, yes) +
                             "1000 press print\n" + tap(1300, yes);
  const auto t0 = std::chrono::steady_clock::now();  // the script's clock starts in create
  auto ui = TouchUi::create(options(script));
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kPreview, "");
  EXPECT_EQ(next(**ui, 5000ms), UiAction::kPrint);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 1300ms);  // not before Yes was tapped
  EXPECT_EQ(next(**ui, 2000ms), UiAction::kEnd);             // the script's end, no second print
  EXPECT_EQ((*ui)->input_error(), "");
}

TEST(TouchUiTest, StaffGestureOpensThePinPadAndStaffButtonsNameTheirJob) {
  const ui::ScreenLayout pad = ui::pin_pad_layout(config());
  auto key = [&](const std::string& id) { return pad.find(id)->rect.centre(); };
  std::ostringstream script;
  int64_t t = 0;
  // Hold the top-right corner on attract: not a "touch" (that would start a session).
  script << 10 << " down 0 " << kW - 30 << " 30\n" << 610 << " up 0\n";
  t = 610;
  for (const char* id : {"pin_2", "pin_4", "pin_6", "pin_8", "pin_ok"}) {
    const Eigen::Vector2d c = key(id);
    script << (t += 60) << " tap " << std::lround(c.x()) << " " << std::lround(c.y()) << "\n";
  }
  const ui::ScreenLayout staff = ui::screen_layout(SessionState::kStaff, config());
  const Eigen::Vector2d approve = staff.find("job_1_approve")->rect.centre();
  const Eigen::Vector2d empty_row = staff.find("job_2_cancel")->rect.centre();
  const Eigen::Vector2d exit = staff.find("staff_exit")->rect.centre();
  script << (t += 60) << " wait staff\n";
  for (const Eigen::Vector2d& c : {empty_row, approve, exit}) {
    script << (t += 60) << " tap " << std::lround(c.x()) << " " << std::lround(c.y()) << "\n";
  }
  auto ui = TouchUi::create(options(script.str()));
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kAttract, "");
  EXPECT_EQ(next(**ui), UiAction::kStaffPin);
  EXPECT_EQ((*ui)->take_pin(), "2468");
  kiosk::SessionView view;
  view.staff_jobs = {"#14  K7Q-4M2  printing", "#9  P2X-9RT  waiting for approval"};
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kStaff, "");
  EXPECT_EQ(next(**ui), UiAction::kStaffCommand);
  kiosk::StaffCommand c = (*ui)->take_staff_command();
  EXPECT_EQ(c.verb, kiosk::StaffCommand::Verb::kApprove);
  EXPECT_EQ(c.job_id, 9);
  EXPECT_EQ(next(**ui), UiAction::kStaffCommand);
  c = (*ui)->take_staff_command();
  EXPECT_EQ(c.verb, kiosk::StaffCommand::Verb::kExit);
}

TEST(TouchUiTest, IdleCountdownShowsBeforeTheTimeoutAndGoesWithAttract) {
  auto o = options("0 wait ticket\n");
  o.idle_timeout_s = 3;
  o.countdown_s = 1;
  auto ui = TouchUi::create(o);
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kPreview, "");
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  auto darkness = [](const cv::Mat& f) { return cv::mean(f)[1]; };
  const cv::Mat early = (*ui)->last_frame();
  ASSERT_FALSE(early.empty());
  std::this_thread::sleep_for(2300ms);
  const cv::Mat late = (*ui)->last_frame();
  // The overlay darkens the whole screen and puts a card in the middle.
  EXPECT_LT(darkness(late), darkness(early) - 40);
  EXPECT_EQ((*ui)->next_action(10ms), UiAction::kNone);  // the daemon counts the idle time
  (*ui)->show(SessionState::kAttract, "");
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  EXPECT_GT(darkness((*ui)->last_frame()), darkness(late) + 40);
}

TEST(TouchUiTest, TheIdleCountdownStillRunsOverThePrintDialog) {
  const Eigen::Vector2d print =
      ui::screen_layout(SessionState::kPreview, config()).find("print")->rect.centre();
  auto o = options("0 wait preview\n50 tap " + std::to_string(std::lround(print.x())) + " " +
                   std::to_string(std::lround(print.y())) + "\n100 wait ticket\n");
  o.idle_timeout_s = 3;
  o.countdown_s = 1;
  auto ui = TouchUi::create(o);
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kPreview, "");
  std::this_thread::sleep_for(400ms);
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  auto darkness = [](const cv::Mat& f) { return cv::mean(f)[1]; };
  const cv::Mat preview_only = [&] {
    auto plain = TouchUi::create(options("0 wait ticket\n"));
    EXPECT_TRUE(plain);
    (*plain)->show(SessionState::kPreview, "");
    EXPECT_TRUE((*plain)->wait_frames(2, 5000ms));
    return (*plain)->last_frame();
  }();
  const cv::Mat dialog = (*ui)->last_frame();
  ASSERT_FALSE(dialog.empty());
  EXPECT_LT(darkness(dialog), darkness(preview_only) - 20);  // the dialog dims the preview
  EXPECT_EQ((*ui)->next_action(10ms), UiAction::kNone);      // and reports nothing
  std::this_thread::sleep_for(2300ms);
  const cv::Mat late = (*ui)->last_frame();
  EXPECT_LT(darkness(late), darkness(dialog) - 20);  // the countdown over it
  (*ui)->show(SessionState::kAttract, "");           // the daemon's idle timeout: the dialog goes
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  EXPECT_GT(darkness((*ui)->last_frame()), darkness(dialog) + 20);
}

TEST(TouchUiTest, AFailedExpectEndsTheInputWithFileAndLine) {
  auto ui = TouchUi::create(options("0 expect preview\n"));
  ASSERT_TRUE(ui) << ui.error().message;
  EXPECT_EQ(next(**ui), UiAction::kEnd);
  EXPECT_EQ((*ui)->input_error(), "session.touch:1: expected `preview`, the kiosk shows `attract`");
}

// Each session replays the script from its first line.
TEST(TouchUiTest, RewindReplaysTheScriptForTheNextSession) {
  auto ui = TouchUi::create(options("0 press touch\n"));
  ASSERT_TRUE(ui) << ui.error().message;
  EXPECT_EQ(next(**ui), UiAction::kTouch);
  EXPECT_EQ(next(**ui), UiAction::kEnd);
  (*ui)->rewind_input();
  EXPECT_EQ(next(**ui), UiAction::kTouch);
  EXPECT_EQ(next(**ui), UiAction::kEnd);
}

TEST(TouchUiTest, UnknownBackendsFailCleanly) {
  TouchUiOptions o = options("");
  o.display = "hologram";
  auto ui = TouchUi::create(o);
  ASSERT_FALSE(ui);
  EXPECT_NE(ui.error().message.find("unknown display backend 'hologram'"), std::string::npos);
  o.display = "offscreen";
  o.input = "telepathy";
  auto ui2 = TouchUi::create(o);
  ASSERT_FALSE(ui2);
  EXPECT_NE(ui2.error().message.find("unknown touch input 'telepathy'"), std::string::npos);
}

}  // namespace
}  // namespace cs::touch_ui

namespace cs::touch_ui {
namespace {

// The capture screen shows the frames handed to show_viewfinder; the preview turntable shows the
// textured build/creature.obj (+ creature_texture.png) next to the model set_view names.
TEST(TouchUiTest, ViewfinderFramesAndTheBuiltModelAreOnScreen) {
  auto ui = TouchUi::create(options("0 wait ticket\n"));
  ASSERT_TRUE(ui) << ui.error().message;
  (*ui)->show(SessionState::kCapture, "");
  (*ui)->show_viewfinder(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 255, 0)));  // pure green
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  const ui::Element* vf = ui::screen_layout(SessionState::kCapture, config()).find("viewfinder");
  ASSERT_NE(vf, nullptr);
  const Eigen::Vector2d c = vf->rect.centre();
  cv::Mat frame = (*ui)->last_frame();
  ASSERT_FALSE(frame.empty());
  EXPECT_EQ(frame.at<cv::Vec4b>(static_cast<int>(c.y()), static_cast<int>(c.x())),
            cv::Vec4b(0, 255, 0, 255));

  // A red-textured ellipsoid as the build's OBJ.
  const auto dir = fresh_dir("preview");
  std::filesystem::create_directories(dir / "build");
  TexturedMesh blob = testing::textured_pig_blob();
  blob.texture = cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));
  std::ofstream(dir / "build/creature.obj") << textured_obj_text(
      "creature", blob.mesh, blob.uv, blob.face_uv, "creature.mtl", "creature");
  ASSERT_TRUE(cv::imwrite((dir / "build/creature_texture.png").string(), blob.texture));
  kiosk::SessionView view;
  view.session_dir = dir;
  view.model = dir / "build/creature.glb";
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kPreview, "");
  ASSERT_TRUE((*ui)->wait_frames(2, 5000ms));
  frame = (*ui)->last_frame();
  const ui::Element* tt = ui::screen_layout(SessionState::kPreview, config()).find("turntable");
  ASSERT_NE(tt, nullptr);
  const Eigen::Vector2d t = tt->rect.centre();
  const cv::Vec4b px = frame.at<cv::Vec4b>(static_cast<int>(t.y()), static_cast<int>(t.x()));
  // Shaded red: the red channel dominates, green and blue stay dark.
  EXPECT_GT(px[2], 120);
  EXPECT_LT(px[1], 40);
  EXPECT_LT(px[0], 40);
}

// The preview shows what is printed: build/creature_print.obj, the printable toy in printer
// millimetres (z up from the plate), rather than creature.obj, standing upright. The toy is a
// red square pyramid on the plate (base 40 x 40 mm at z = 0, apex 100 mm up); a green
// creature.obj beside it must not be shown. Upright: taller than wide, wide at the bottom and
// pointed at the top, whatever the turntable's angle.
TEST(TouchUiTest, ThePreviewShowsThePrintableToyStandingUp) {
  const auto dir = fresh_dir("printable_toy");
  std::filesystem::create_directories(dir / "build");
  TexturedMesh pyramid;
  pyramid.mesh.V.resize(5, 3);
  pyramid.mesh.V << 105, 85, 0, 145, 85, 0, 145, 125, 0, 105, 125, 0, 125, 105, 100;
  pyramid.mesh.F.resize(6, 3);
  pyramid.mesh.F << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2;
  pyramid.uv = Eigen::MatrixX2d::Constant(1, 2, 0.5);
  pyramid.face_uv = Eigen::MatrixX3i::Zero(6, 3);
  std::ofstream(dir / "build/creature_print.obj")
      << textured_obj_text("creature_print", pyramid.mesh, pyramid.uv, pyramid.face_uv,
                           "creature_print.mtl", "creature");
  ASSERT_TRUE(cv::imwrite((dir / "build/creature_print_texture.png").string(),
                          cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 255))));
  TexturedMesh blob = testing::textured_pig_blob();  // the drawing-frame model: green
  blob.texture = cv::Mat(64, 64, CV_8UC3, cv::Scalar(0, 255, 0));
  std::ofstream(dir / "build/creature.obj") << textured_obj_text(
      "creature", blob.mesh, blob.uv, blob.face_uv, "creature.mtl", "creature");
  ASSERT_TRUE(cv::imwrite((dir / "build/creature_texture.png").string(), blob.texture));

  auto ui = TouchUi::create(options("0 wait ticket\n"));
  ASSERT_TRUE(ui) << ui.error().message;
  kiosk::SessionView view;
  view.session_dir = dir;
  view.model = dir / "build/creature.glb";
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kPreview, "");
  const ui::Element* tt = ui::screen_layout(SessionState::kPreview, config()).find("turntable");
  ASSERT_NE(tt, nullptr);
  const cv::Rect turntable(static_cast<int>(tt->rect.x), static_cast<int>(tt->rect.y),
                           static_cast<int>(tt->rect.w), static_cast<int>(tt->rect.h));
  for (int look = 0; look < 3; ++look) {  // a few turntable angles
    ASSERT_TRUE((*ui)->wait_frames(look == 0 ? 2 : 15, 5000ms));
    const cv::Mat frame = (*ui)->last_frame()(turntable);
    int top = frame.rows, bottom = -1, left = frame.cols, right = -1, green = 0;
    std::vector<int> row_width(static_cast<size_t>(frame.rows), 0);
    for (int y = 0; y < frame.rows; ++y) {
      for (int x = 0; x < frame.cols; ++x) {
        const cv::Vec4b px = frame.at<cv::Vec4b>(y, x);
        if (px[1] > 120 && px[2] < 60 && px[0] < 60) ++green;
        if (!(px[2] > 50 && px[1] < 40 && px[0] < 40)) continue;  // shaded red: the toy
        top = std::min(top, y), bottom = std::max(bottom, y);
        left = std::min(left, x), right = std::max(right, x);
        ++row_width[static_cast<size_t>(y)];
      }
    }
    EXPECT_EQ(green, 0) << "creature.obj was shown, look " << look;
    ASSERT_GT(bottom, top) << "no toy on the turntable, look " << look;
    const int height = bottom - top + 1, width = right - left + 1;
    EXPECT_GT(height, 1.1 * width) << "look " << look;  // lying down it would be a square
    const int near_top = row_width[static_cast<size_t>(top + height / 5)];
    const int near_bottom = row_width[static_cast<size_t>(bottom - height / 5)];
    EXPECT_GT(near_bottom, 2 * near_top) << "look " << look;  // not upside down
  }
}

// A filament printer's build: set_view gives build/filament_preview.png's filament preview,
// and the preview shows its filament panel and a swatch per filament used, with the turntable
// moved to the left half; without it (IPP) the screen is the plain preview again.
TEST(TouchUiTest, TheFilamentPreviewIsShownNextToTheTurntableOnlyWhenThereIsOne) {
  const auto dir = fresh_dir("filament_preview");
  std::filesystem::create_directories(dir / "build");
  // A synthetic preview: grey labels and swatch rows, a green square in the filament panel.
  const int panel = 100, top = 30;
  cv::Mat image(top + panel + 40, 2 * panel, CV_8UC3, cv::Scalar(166, 156, 150));
  image(cv::Rect(panel + 20, top + 20, panel - 40, panel - 40)).setTo(cv::Scalar(60, 160, 40));
  ASSERT_TRUE(cv::imwrite((dir / "build/filament_preview.png").string(), image));
  // What the daemon reads from filament_preview.json beside it.
  kiosk::FilamentPreview preview;
  preview.image = dir / "build/filament_preview.png";
  preview.panel_px = panel;
  preview.panel_top = top;
  preview.background = {0x96, 0x9c, 0xa6};
  preview.used = {{"red", {0xc0, 0x28, 0x2d}}, {"blue", {0x15, 0x65, 0xc0}}};

  auto ui = TouchUi::create(options("0 wait ticket\n"));
  ASSERT_TRUE(ui) << ui.error().message;
  kiosk::SessionView view;
  view.session_dir = dir;
  view.filament_preview = preview;
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kPreview, "");
  ASSERT_TRUE((*ui)->wait_frames(3, 5000ms));
  cv::Mat frame = (*ui)->last_frame();
  const ui::ScreenLayout layout = ui::preview_layout(config(), 2);
  auto at = [&](const cv::Mat& f, const Eigen::Vector2d& p) {
    const cv::Vec4b px = f.at<cv::Vec4b>(static_cast<int>(p.y()), static_cast<int>(p.x()));
    return cv::Vec3f(px[0], px[1], px[2]);
  };
  const Eigen::Vector2d centre = layout.find("filament_panel")->rect.centre();
  EXPECT_LT(cv::norm(at(frame, centre) - cv::Vec3f(60, 160, 40)), 20.0);
  const ui::Rect& r0 = layout.find("filament_swatch_0")->rect;
  const ui::Rect& r1 = layout.find("filament_swatch_1")->rect;
  EXPECT_LT(
      cv::norm(at(frame, {r0.x + r0.w / 2.0, r0.y + r0.h / 5.0}) - cv::Vec3f(0x2d, 0x28, 0xc0)),
      12.0);
  EXPECT_LT(
      cv::norm(at(frame, {r1.x + r1.w / 2.0, r1.y + r1.h / 5.0}) - cv::Vec3f(0xc0, 0x65, 0x15)),
      12.0);
  // The turntable is the left half: the plain preview's turntable reaches past the middle.
  EXPECT_LT(layout.find("turntable")->rect.x + layout.find("turntable")->rect.w, kW / 2 + 1);

  // An IPP build (no filament preview): the panel's place is the screen's background again.
  view.filament_preview.reset();
  (*ui)->set_view(view);
  ASSERT_TRUE((*ui)->wait_frames(3, 5000ms));
  frame = (*ui)->last_frame();
  EXPECT_GT(cv::norm(at(frame, centre) - cv::Vec3f(60, 160, 40)), 100.0);
  EXPECT_LT(cv::norm(at(frame, {r0.x + r0.w / 2.0, r0.y + r0.h / 5.0}) -
                     cv::Vec3f(0xE0, 0xF4, 0xFF)),  // kBackground, BGR
            12.0);

  // The staff screen: the job line whose build has a filament preview shows it at its right
  // end; the other line does not.
  view.staff_jobs = {"14 K7Q-4M2 printing", "13 P2X-9RT done"};
  view.staff_job_previews = {preview, std::nullopt};
  (*ui)->set_view(view);
  (*ui)->show(SessionState::kStaff, "");
  ASSERT_TRUE((*ui)->wait_frames(3, 5000ms));
  frame = (*ui)->last_frame();
  const ui::ScreenLayout staff = ui::screen_layout(SessionState::kStaff, config());
  for (int row = 0; row < 2; ++row) {
    const ui::Rect& line = staff.find("job_" + std::to_string(row))->rect;
    const Eigen::Vector2d thumb{line.x + line.w - line.h / 2.0, line.y + line.h / 2.0};
    const double to_green = cv::norm(at(frame, thumb) - cv::Vec3f(60, 160, 40));
    if (row == 0)
      EXPECT_LT(to_green, 25.0);
    else
      EXPECT_GT(to_green, 100.0);
  }
}

}  // namespace
}  // namespace cs::touch_ui
