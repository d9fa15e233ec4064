// The annotate screen replayed from touch scripts (docs/session.md format, parsed by the
// daemon's own parser): tracing an outline, setting a plane, placing two landmark pairs,
// editing a midline and making a twin give exactly the checked-in annotation file; undo
// restores each previous file byte for byte; scribbles, tap storms and strokes outside the
// drawing never crash and leave a known state.
//
// The script tests/data/touch_ui/annotate_session.touch is made by session_script() below
// (so a layout change shows up as a diff); CS_UPDATE_TOUCH_UI_GOLDEN=1 rewrites it and the
// expected file after a deliberate change.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "session/touch_script.h"
#include "tests/touch_ui/touch_ui_test_util.h"
#include "touch_ui/annotate_controller.h"

namespace cs::ui {
namespace {

namespace fs = std::filesystem;
using kiosk::TouchEvent;

const fs::path kData = fs::path(CS_SOURCE_DIR) / "tests/data/touch_ui";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}
bool update_golden() { return std::getenv("CS_UPDATE_TOUCH_UI_GOLDEN") != nullptr; }

// Writes touch-script lines for gestures on the annotate screen.
class ScriptWriter {
 public:
  explicit ScriptWriter(const AnnotateController& c) : c_(c) {}
  void comment(const std::string& text) { out_ << "# " << text << "\n"; }
  void tap_element(const std::string& id) {
    const Element* e = c_.layout().find(id);
    if (!e) throw std::runtime_error("no element " + id);
    const Eigen::Vector2d p = e->rect.centre();
    t_ += 300;
    out_ << t_ << " tap " << static_cast<int>(p.x()) << " " << static_cast<int>(p.y()) << "\n";
  }
  void tap_image(const Point2& image) {
    const Eigen::Vector2i s = screen(image);
    t_ += 300;
    out_ << t_ << " tap " << s.x() << " " << s.y() << "\n";
  }
  void stroke_image(const std::vector<Point2>& image) {
    t_ += 300;
    for (size_t i = 0; i < image.size(); ++i) {
      const Eigen::Vector2i s = screen(image[i]);
      out_ << t_ << (i == 0 ? " down 0 " : " move 0 ") << s.x() << " " << s.y() << "\n";
      t_ += 16;
    }
    out_ << t_ << " up 0\n";
  }
  void press(const std::string& button) {
    t_ += 300;
    out_ << t_ << " press " << button << "\n";
  }
  std::string text() const { return out_.str(); }

 private:
  Eigen::Vector2i screen(const Point2& image) const {
    const Eigen::Vector2d s = c_.viewport().to_screen(image);
    return {static_cast<int>(std::lround(s.x())), static_cast<int>(std::lround(s.y()))};
  }
  const AnnotateController& c_;
  std::ostringstream out_;
  int64_t t_ = 0;
};

std::vector<Point2> line(const Point2& a, const Point2& b, int n) {
  std::vector<Point2> out;
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return out;
}

// The whole session. Traces are sloppy (a few px of wobble, a few % too large) so that the
// snapping does the work. The controller is used only for its layout (where things are).
std::string session_script(AnnotateController& c, const test::CreatureDrawing& d) {
  ScriptWriter w(c);
  w.comment("annotate screen, 1920 x 1080, the generated 800 x 600 creature drawing");
  w.comment("trace the body (outline tool is the first tool)");
  w.stroke_image(test::ellipse_trace(d.body, 110, 6.0, 1.03, 0.2));
  w.comment("symmetry plane: drag a line from the body's centre");
  w.tap_element("tool_plane");
  w.stroke_image(line(d.body.centre, d.body.centre + Point2(60, -30), 12));
  w.comment("midline: drag across the body, then bend it at its middle dot");
  w.tap_element("tool_midline");
  w.stroke_image(line({330, 180}, {350, 480}, 20));
  w.stroke_image(line({340, 330}, {375, 335}, 8));
  w.comment("a new part: the head, traced");
  w.tap_element("add_part");
  w.stroke_image(test::ellipse_trace(d.head, 70, 5.0, 1.04, 1.0));
  w.comment("two landmark pairs on the head: the eyes, then the cheeks");
  w.tap_element("tool_landmarks");
  w.tap_image(d.eye_left);
  w.tap_image(d.eye_right);
  w.tap_image({570, 240});
  w.tap_image({630, 240});
  w.comment("a leg, then its twin on the far side");
  w.tap_element("add_part");
  w.stroke_image(test::ellipse_trace(d.leg, 50, 4.0, 1.05, 2.0));
  w.tap_element("make_twin");
  w.press("make_it");
  return w.text();
}

struct Replay {
  std::vector<ControllerResult> results;
  std::vector<UiAction> actions;
};

// Replays parsed script events on the controller (tap = down + up; press = a tap on the
// button's centre; wait/expect have no state machine to wait for here).
Replay replay(AnnotateController& c, const std::vector<TouchEvent>& events,
              const std::function<void(const ControllerResult&)>& after = {}) {
  Replay r;
  auto send = [&](TouchPoint::Phase phase, int finger, double x, double y, int64_t t) {
    const ControllerResult res = c.handle({phase, finger, x, y, t});
    r.results.push_back(res);
    if (res.action != UiAction::kNone) r.actions.push_back(res.action);
    if (after) after(res);
    if (std::getenv("CS_TOUCH_UI_DEBUG") && phase == TouchPoint::Phase::kUp)
      std::printf("t=%lld msg=%s changed=%d\n", static_cast<long long>(t), c.view().message.c_str(),
                  res.annotations_changed);
  };
  for (const TouchEvent& e : events) {
    switch (e.kind) {
      case TouchEvent::kDown:
        send(TouchPoint::Phase::kDown, e.finger, e.x, e.y, e.t_ms);
        break;
      case TouchEvent::kMove:
        send(TouchPoint::Phase::kMove, e.finger, e.x, e.y, e.t_ms);
        break;
      case TouchEvent::kUp:
        send(TouchPoint::Phase::kUp, e.finger, e.x, e.y, e.t_ms);
        break;
      case TouchEvent::kTap:
        send(TouchPoint::Phase::kDown, 0, e.x, e.y, e.t_ms);
        send(TouchPoint::Phase::kUp, 0, e.x, e.y, e.t_ms);
        break;
      case TouchEvent::kPress: {
        for (const Element& el : c.layout().elements)
          if (el.action == e.action) {
            const Eigen::Vector2d p = el.rect.centre();
            send(TouchPoint::Phase::kDown, 0, p.x(), p.y(), e.t_ms);
            send(TouchPoint::Phase::kUp, 0, p.x(), p.y(), e.t_ms);
            break;
          }
        break;
      }
      case TouchEvent::kWait:
      case TouchEvent::kExpect:
        break;
    }
  }
  return r;
}

std::vector<TouchEvent> parse(const std::string& text, const std::string& name) {
  auto events = kiosk::parse_touch_script(text, name);
  if (!events) throw std::runtime_error(events.error().message);
  return *events;
}

struct Fixture {
  test::CreatureDrawing drawing = test::make_creature_drawing();
  std::unique_ptr<AnnotateController> controller() const {
    return std::make_unique<AnnotateController>(ScreenConfig{}, drawing.bgr, 800, 600);
  }
};

TEST(AnnotateController, CheckedInSessionScriptIsTheGeneratedOne) {
  Fixture f;
  auto c = f.controller();
  const std::string script = session_script(*c, f.drawing);
  const fs::path file = kData / "annotate_session.touch";
  if (update_golden()) write_file(file, script);
  EXPECT_EQ(read_file(file), script) << "layout changed? CS_UPDATE_TOUCH_UI_GOLDEN=1 rewrites it";
}

TEST(AnnotateController, SessionScriptGivesExactlyTheExpectedAnnotationFile) {
  Fixture f;
  auto c = f.controller();
  const fs::path script = kData / "annotate_session.touch";
  const std::vector<TouchEvent> events = parse(read_file(script), script.string());
  const Replay r = replay(*c, events);
  const std::string file = c->editor().file_text();
  const fs::path expected = kData / "annotate_session.expected.json";
  if (update_golden()) write_file(expected, file);
  EXPECT_EQ(file, read_file(expected));
  if (std::getenv("CS_TOUCH_UI_DEBUG")) {  // an overlay to look at
    cv::Mat overlay = f.drawing.bgr.clone();
    for (const PartAnnotation& p : c->editor().annotations().parts) {
      std::vector<cv::Point> poly;
      for (const Point2& q : p.outline)
        poly.emplace_back(static_cast<int>(q.x() * 16 - 8), static_cast<int>(q.y() * 16 - 8));
      cv::polylines(overlay, std::vector<std::vector<cv::Point>>{poly}, true,
                    cv::Scalar(255, 0, 255), 1, cv::LINE_AA, 4);
      for (const Point2& q : p.midline)
        cv::circle(overlay, cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y())), 4,
                   cv::Scalar(255, 0, 0), cv::FILLED);
      for (const LandmarkPair& lm : p.landmarks)
        cv::line(overlay, cv::Point(static_cast<int>(lm.first.x()), static_cast<int>(lm.first.y())),
                 cv::Point(static_cast<int>(lm.second.x()), static_cast<int>(lm.second.y())),
                 cv::Scalar(0, 0, 255), 2);
    }
    cv::imwrite((fs::path(CS_BINARY_DIR) / "touch_ui_session_overlay.png").string(), overlay);
  }

  // And it is what the session meant.
  ASSERT_EQ(r.actions, std::vector<UiAction>{UiAction::kMakeIt});
  AnnotationLoadOptions o;
  o.drawing_size = Eigen::Vector2i(800, 600);
  const AnnotationLoadResult parsed = parse_annotations(file, o);
  ASSERT_TRUE(parsed.ok()) << parsed.problems.front().path << ": "
                           << parsed.problems.front().message;
  const Annotations& a = *parsed.annotations;
  ASSERT_EQ(a.parts.size(), 4u);
  EXPECT_EQ(a.parts[0].name, "body");
  EXPECT_EQ(a.parts[1].name, "head");
  EXPECT_EQ(a.parts[2].name, "part_3");
  EXPECT_EQ(a.parts[3].name, "part_4");
  auto median_distance = [](const test::DrawnEllipse& e, const std::vector<Point2>& pts) {
    std::vector<double> d;
    for (const Point2& p : pts) d.push_back(test::distance_to_ellipse(e, p));
    std::sort(d.begin(), d.end());
    return d[d.size() / 2];
  };
  EXPECT_LE(median_distance(f.drawing.body, a.parts[0].outline), 2.0);  // snapped
  EXPECT_LE(median_distance(f.drawing.head, a.parts[1].outline), 2.0);
  EXPECT_EQ(a.parts[0].symmetry.kind, SymmetryAnnotation::Kind::kExplicit);
  EXPECT_NEAR(a.parts[0].symmetry.direction.x(), 2 / std::sqrt(5.0), 0.01);
  EXPECT_NEAR(a.parts[0].symmetry.direction.y(), -1 / std::sqrt(5.0), 0.01);
  // Drag length sqrt(60^2 + 30^2) = 67 px on a radius of about 175 px: asin(0.38) = 22.5 deg.
  EXPECT_NEAR(a.parts[0].symmetry.angle_deg, 22.5, 1.0);
  ASSERT_EQ(a.parts[0].midline.size(), 5u);
  EXPECT_NEAR(a.parts[0].midline[2].x(), 375, 1.0);  // the bent middle dot
  ASSERT_EQ(a.parts[1].landmarks.size(), 2u);
  EXPECT_LT((a.parts[1].landmarks[0].first - f.drawing.eye_left).norm(), 1.0);
  EXPECT_LT((a.parts[1].landmarks[0].second - f.drawing.eye_right).norm(), 1.0);
  EXPECT_EQ(a.parts[3].mirror_of, std::optional<std::string>("part_3"));
  EXPECT_EQ(a.parts[3].twin, 2);
  EXPECT_EQ(a.parts[2].parent, 0);
  EXPECT_EQ(a.parts[3].parent, 0);

  // What the painter is told to draw, in screen px.
  const AnnotateView v = c->view();
  EXPECT_EQ(v.selected_part, 3);
  ASSERT_EQ(v.outlines.size(), 4u);
  ASSERT_EQ(v.outlines[0].size(), a.parts[0].outline.size());
  EXPECT_LT((v.outlines[0][0] - c->viewport().to_screen(a.parts[0].outline[0])).norm(), 1e-9);
  ASSERT_EQ(v.landmarks[1].size(), 2u);
  EXPECT_LT((v.landmarks[1][0].first - c->viewport().to_screen(f.drawing.eye_left)).norm(),
            c->viewport().scale);
  EXPECT_TRUE(v.valid);
  EXPECT_TRUE(v.stroke.empty());
}

TEST(AnnotateController, UndoRestoresThePreviousFileByteForByte) {
  Fixture f;
  auto c = f.controller();
  const fs::path script = kData / "annotate_session.touch";
  std::vector<std::string> files{c->editor().file_text()};
  replay(*c, parse(read_file(script), script.string()), [&](const ControllerResult& r) {
    if (r.annotations_changed) files.push_back(c->editor().file_text());
  });
  // Start; trace, plane, midline, bend, new part, trace, two pairs, new part, trace, twin.
  ASSERT_EQ(files.size(), 12u);
  const Eigen::Vector2d undo = c->layout().find("undo")->rect.centre();
  for (int i = static_cast<int>(files.size()) - 2; i >= 0; --i) {
    const ControllerResult r = c->handle({TouchPoint::Phase::kDown, 0, undo.x(), undo.y(), 0});
    EXPECT_TRUE(r.annotations_changed);
    c->handle({TouchPoint::Phase::kUp, 0, undo.x(), undo.y(), 0});
    ASSERT_EQ(c->editor().file_text(), files[static_cast<size_t>(i)]) << "undo to step " << i;
  }
}

TEST(AnnotateController, ButtonsActOnPressAndMakeItNeedsAValidFile) {
  Fixture f;
  auto c = f.controller();
  const Eigen::Vector2d make_it = c->layout().find("make_it")->rect.centre();
  ControllerResult r = c->handle({TouchPoint::Phase::kDown, 0, make_it.x(), make_it.y(), 0});
  EXPECT_EQ(r.action, UiAction::kNone);  // nothing traced yet
  EXPECT_EQ(c->view().message, "Trace around the body with your finger.");
  c->handle({TouchPoint::Phase::kUp, 0, make_it.x(), make_it.y(), 10});
  const Eigen::Vector2d retake = c->layout().find("retake")->rect.centre();
  r = c->handle({TouchPoint::Phase::kDown, 0, retake.x(), retake.y(), 20});
  EXPECT_EQ(r.action, UiAction::kRetake);  // on press, not on release
  r = c->handle({TouchPoint::Phase::kUp, 0, retake.x(), retake.y(), 30});
  EXPECT_EQ(r.action, UiAction::kNone);
  const Eigen::Vector2d close = c->layout().find("close")->rect.centre();
  EXPECT_EQ(c->handle({TouchPoint::Phase::kDown, 0, close.x(), close.y(), 40}).action,
            UiAction::kCancel);
  c->handle({TouchPoint::Phase::kUp, 0, close.x(), close.y(), 50});
  // The plane tool: a plane drag needs an outline first.
  const Eigen::Vector2d plane = c->layout().find("tool_plane")->rect.centre();
  c->handle({TouchPoint::Phase::kDown, 0, plane.x(), plane.y(), 60});
  c->handle({TouchPoint::Phase::kUp, 0, plane.x(), plane.y(), 70});
  EXPECT_EQ(c->tool(), Tool::kPlane);
}

TEST(AnnotateController, LiveAnnotationsFollowTheFingerDuringAPlaneDrag) {
  Fixture f;
  auto c = f.controller();
  ASSERT_TRUE(c->editor().set_outline_from_stroke(test::ellipse_trace(f.drawing.body, 100)));
  c->set_tool(Tool::kPlane);
  const DrawingViewport vp = c->viewport();
  const Eigen::Vector2d a = vp.to_screen(f.drawing.body.centre);
  const Eigen::Vector2d b = vp.to_screen(f.drawing.body.centre + Point2(80, 0));
  const std::string before = c->editor().file_text();
  c->handle({TouchPoint::Phase::kDown, 0, a.x(), a.y(), 0});
  const uint64_t rev = c->live_revision();
  const ControllerResult r = c->handle({TouchPoint::Phase::kMove, 0, b.x(), b.y(), 16});
  EXPECT_TRUE(r.live_changed);
  EXPECT_GT(c->live_revision(), rev);
  EXPECT_EQ(c->live_annotations().parts[0].symmetry.kind, SymmetryAnnotation::Kind::kExplicit);
  EXPECT_EQ(c->editor().file_text(), before);  // nothing committed while the finger is down
  const AnnotateView v = c->view();
  ASSERT_TRUE(v.drag_line);
  ASSERT_TRUE(v.rotated_circle);
  EXPECT_LT(v.rotated_circle->minor, v.rotated_circle->major);
  EXPECT_NEAR(v.rotated_circle->major, c->editor().part_radius(0) * vp.scale, 1e-6);
  // A second finger meanwhile is ignored.
  EXPECT_FALSE(c->handle({TouchPoint::Phase::kDown, 1, 100, 100, 20}).annotations_changed);
  c->handle({TouchPoint::Phase::kUp, 1, 100, 100, 25});
  const ControllerResult up = c->handle({TouchPoint::Phase::kUp, 0, b.x(), b.y(), 32});
  EXPECT_TRUE(up.annotations_changed);
  EXPECT_EQ(write_annotations(c->live_annotations()), c->editor().file_text());
  EXPECT_NEAR(c->editor().annotations().parts[0].symmetry.angle_deg,
              std::asin(80 / c->editor().part_radius(0)) * 180 / M_PI, 0.06);
}

TEST(AnnotateController, EditsMadeOnTheEditorShowWithoutATouch) {
  Fixture f;
  auto c = f.controller();
  EXPECT_EQ(c->layout().find("part_1"), nullptr);
  const uint64_t rev = c->live_revision();
  ASSERT_TRUE(c->editor().set_outline_from_stroke(test::ellipse_trace(f.drawing.body, 100)));
  ASSERT_TRUE(c->editor().add_part());
  ASSERT_NE(c->layout().find("part_1"), nullptr);  // resumed or scripted edits relayout
  EXPECT_EQ(c->layout().find("part_1")->icon, "part_selected");
  EXPECT_GT(c->live_revision(), rev);
  EXPECT_EQ(write_annotations(c->live_annotations()), c->editor().file_text());
  EXPECT_EQ(c->view().outlines.size(), 2u);
  EXPECT_EQ(c->view().selected_part, 1);
}

TEST(AnnotateController, StrokeOutsideTheDrawingIsRefusedAndChangesNothing) {
  Fixture f;
  auto c = f.controller();
  ASSERT_TRUE(c->editor().set_outline_from_stroke(test::ellipse_trace(f.drawing.body, 100)));
  const std::string before = c->editor().file_text();
  const DrawingViewport vp = c->viewport();
  // From the drawing's top-left corner far off to the left and back around (off the image).
  std::vector<Point2> off = test::ellipse_trace({{-200, 300}, {150, 250}}, 60);
  c->handle({TouchPoint::Phase::kDown, 0, vp.to_screen({2, 2}).x(), vp.to_screen({2, 2}).y(), 0});
  for (const Point2& p : off)
    c->handle({TouchPoint::Phase::kMove, 0, vp.to_screen(p).x(), vp.to_screen(p).y(), 0});
  const ControllerResult r = c->handle(
      {TouchPoint::Phase::kUp, 0, vp.to_screen(off.back()).x(), vp.to_screen(off.back()).y(), 0});
  EXPECT_FALSE(r.annotations_changed);
  EXPECT_EQ(c->editor().file_text(), before);
  EXPECT_EQ(c->view().message, "Trace on your drawing, inside the picture.");
  // Landmark taps outside the part: refused with a reason, nothing pending.
  c->set_tool(Tool::kLandmarks);
  const Eigen::Vector2d corner = vp.to_screen({5, 5});
  c->handle({TouchPoint::Phase::kDown, 0, corner.x(), corner.y(), 0});
  c->handle({TouchPoint::Phase::kUp, 0, corner.x(), corner.y(), 0});
  EXPECT_EQ(c->view().message, "Tap inside the part.");
  EXPECT_FALSE(c->view().pending_landmark);
  EXPECT_EQ(c->editor().file_text(), before);
  // NaN and off-screen coordinates, ups without downs.
  c->handle({TouchPoint::Phase::kUp, 3, 0, 0, 0});
  c->handle({TouchPoint::Phase::kDown, 0, std::nan(""), 5, 0});
  c->handle({TouchPoint::Phase::kDown, 0, -50000, 1e9, 0});
  c->handle({TouchPoint::Phase::kUp, 0, -50000, 1e9, 0});
  EXPECT_EQ(c->editor().file_text(), before);
}

TEST(AnnotateController, ScribblesAndTapStormsNeverCrashAndUndoBackToTheStart) {
  Fixture f;
  auto c = f.controller();
  const std::string start = c->editor().file_text();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-50, 1970), uy(-50, 1130), step(-40, 40);
  std::uniform_int_distribution<int> finger(0, 2), length(1, 60);
  int actions = 0;
  for (int gesture = 0; gesture < 1500; ++gesture) {
    const int id = finger(rng);
    double x = ux(rng), y = uy(rng);
    const ControllerResult down = c->handle({TouchPoint::Phase::kDown, id, x, y, 0});
    if (down.action != UiAction::kNone) {
      ++actions;
      // Only the daemon's buttons report actions, exactly where screen_button_at has them.
      EXPECT_EQ(down.action, kiosk::screen_button_at(SessionState::kAnnotate, static_cast<int>(x),
                                                     static_cast<int>(y), 1920, 1080));
    }
    const int n = gesture % 3 == 0 ? length(rng) : 0;  // taps and scribbles
    for (int k = 0; k < n; ++k) {
      x += step(rng);
      y += step(rng);
      c->handle({TouchPoint::Phase::kMove, id, x, y, 0});
      if (k % 7 == 3) c->handle({TouchPoint::Phase::kDown, (id + 1) % 3, ux(rng), uy(rng), 0});
    }
    c->handle({TouchPoint::Phase::kUp, id, x, y, 0});
    // Always a known state: a file that is valid, or a reason for the child why not.
    ASSERT_TRUE(c->editor().valid() || !c->editor().why_invalid().empty());
    ASSERT_EQ(c->editor().valid(),
              parse_annotations(c->editor().file_text(), {Eigen::Vector2i(800, 600)}).ok());
  }
  EXPECT_GT(actions, 0);
  while (c->editor().can_undo()) ASSERT_TRUE(c->editor().undo());
  EXPECT_EQ(c->editor().file_text(), start);
}

}  // namespace
}  // namespace cs::ui
