// The annotation editor: parts, the four tools, twin, thickness, depth, validity, undo and
// autosave, on an 800 x 600 drawing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/core/polygon.h"
#include "tests/touch_ui/touch_ui_test_util.h"
#include "touch_ui/annotation_editor.h"

namespace cs::ui {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const test::DrawnEllipse kBody{{360, 330}, {220, 140}};
const test::DrawnEllipse kHead{{600, 200}, {95, 95}};

TEST(AnnotationEditor, StartsWithAnEmptyBodyThatIsNotYetValid) {
  AnnotationEditor editor(800, 600);
  ASSERT_EQ(editor.part_count(), 1);
  EXPECT_EQ(editor.annotations().parts[0].name, "body");
  EXPECT_EQ(editor.selected(), 0);
  EXPECT_FALSE(editor.valid());
  EXPECT_EQ(editor.why_invalid(), "Trace around the body with your finger.");
  EXPECT_FALSE(editor.can_undo());
}

TEST(AnnotationEditor, OutlineFromAStrokeIsClosedSimpleAndValid) {
  AnnotationEditor editor(800, 600);
  // A finger trace that passes its start and runs on for a quarter turn, spiralling inwards:
  // the extra part is cut off.
  std::vector<Point2> stroke = test::ellipse_trace(kBody, 200, 0, 1.0, 0.0);
  for (int k = 0; k < 50; ++k) {
    const double t = -2 * M_PI * k / 200, scale = 1.0 - 0.001 * k;
    stroke.emplace_back(360 + scale * 220 * std::cos(t), 330 + scale * 140 * std::sin(t));
  }
  ASSERT_TRUE(editor.set_outline_from_stroke(stroke)) << editor.why_invalid();
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();
  const auto& outline = editor.annotations().parts[0].outline;
  EXPECT_FALSE(polygon::find_self_intersection(outline));
  EXPECT_GE(outline.size(), 20u);
  EXPECT_LE(outline.size(), 200u);  // simplified
  const double area = std::abs(polygon::signed_area(outline));
  EXPECT_NEAR(area, M_PI * 220 * 140, 0.03 * M_PI * 220 * 140);
  for (const Point2& p : outline) EXPECT_LE(test::distance_to_ellipse(kBody, p), 1.0);
  EXPECT_EQ(editor.undo_depth(), 1);
}

TEST(AnnotationEditor, BadStrokesAreRefusedAndChangeNothing) {
  AnnotationEditor editor(800, 600);
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  const std::string before = editor.file_text();
  // A figure eight: half its area would be cut away.
  std::vector<Point2> eight;
  for (int k = 0; k < 200; ++k) {
    const double t = 2 * M_PI * k / 200;
    eight.emplace_back(400 + 200 * std::sin(t), 300 + 120 * std::sin(2 * t));
  }
  EditResult r = editor.set_outline_from_stroke(eight);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.reason, "Your line crosses itself. Trace around the part once.");
  // Outside the drawing, a dot, nothing, NaN.
  r = editor.set_outline_from_stroke(test::ellipse_trace({{-300, -300}, {100, 80}}, 60));
  EXPECT_EQ(r.reason, "Trace on your drawing, inside the picture.");
  EXPECT_FALSE(editor.set_outline_from_stroke({{10, 10}, {10.5, 10.5}}));
  EXPECT_FALSE(editor.set_outline_from_stroke({}));
  EXPECT_FALSE(editor.set_outline_from_stroke({{1, 1}, {std::nan(""), 2}, {3, std::nan("")}}));
  EXPECT_FALSE(editor.set_outline({{0, 0}, {2, 0}, {0, 2}}));  // under 16 px^2
  EXPECT_EQ(editor.file_text(), before);
  EXPECT_EQ(editor.undo_depth(), 1);
}

TEST(AnnotationEditor, PlaneFromTheDragLine) {
  // Direction of P(n) = the drag; sin(angle) = length / radius.
  SymmetryAnnotation s = plane_from_drag({100, 100}, {150, 100}, 100);
  EXPECT_EQ(s.kind, SymmetryAnnotation::Kind::kExplicit);
  EXPECT_EQ(s.direction, Point2(1, 0));
  EXPECT_DOUBLE_EQ(s.angle_deg, 30.0);
  s = plane_from_drag({0, 0}, {0, -500}, 100);  // longer than the radius: the 85 degree limit
  EXPECT_EQ(s.direction, Point2(0, -1));
  EXPECT_DOUBLE_EQ(s.angle_deg, 85.0);
  s = plane_from_drag({0, 0}, {30, 40}, 100);
  EXPECT_EQ(s.direction, Point2(0.6, 0.8));
  EXPECT_NEAR(s.angle_deg, 30.0, 0.05);  // asin(0.5)
  EXPECT_EQ(plane_from_drag({5, 5}, {5, 5}, 100).kind, SymmetryAnnotation::Kind::kAbsent);

  // The rotated circle: radius across the direction, radius cos(angle) along it.
  const Ellipse e = rotated_circle(plane_from_drag({0, 0}, {50, 0}, 100), {10, 20}, 100);
  EXPECT_EQ(e.centre, Point2(10, 20));
  EXPECT_DOUBLE_EQ(e.major, 100);
  EXPECT_NEAR(e.minor, 100 * std::cos(M_PI / 6), 1e-9);
  EXPECT_NEAR(std::abs(e.axis_deg), 90.0, 1e-9);  // long axis vertical for a horizontal drag

  AnnotationEditor editor(800, 600);
  EXPECT_FALSE(editor.set_plane_from_drag({300, 300}, {350, 300}));  // no outline yet
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  const double radius = editor.part_radius(0);
  EXPECT_NEAR(radius, std::sqrt(220.0 * 140.0), 2.0);
  ASSERT_TRUE(editor.set_plane_from_drag({360, 330}, {360 + radius / 2, 330}));
  const auto& sym = editor.annotations().parts[0].symmetry;
  EXPECT_EQ(sym.direction, Point2(1, 0));
  EXPECT_NEAR(sym.angle_deg, 30.0, 0.05);
  EXPECT_TRUE(editor.valid());
  EXPECT_FALSE(editor.set_plane_from_drag({360, 330}, {361, 330}));  // too short a drag
}

TEST(AnnotationEditor, LandmarksMidlineThicknessDepth) {
  AnnotationEditor editor(800, 600);
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  EXPECT_FALSE(editor.add_landmark_pair({300, 300}, {900, 300}));  // outside the part
  EXPECT_FALSE(editor.add_landmark_pair({300, 300}, {301, 300}));  // the same spot
  ASSERT_TRUE(editor.add_landmark_pair({300, 300}, {420, 300}));
  ASSERT_TRUE(editor.add_landmark_pair({320.123, 360}, {400, 360}));
  const auto& lm = editor.annotations().parts[0].landmarks;
  ASSERT_EQ(lm.size(), 2u);
  EXPECT_EQ(lm[0].first, Point2(300, 300));  // in the order tapped
  EXPECT_EQ(lm[1].first, Point2(320.12, 360));

  // A midline dragged across the body, from just outside its top to inside its bottom.
  ASSERT_TRUE(editor.set_midline_from_stroke({{360, 185}, {355, 260}, {365, 330}, {360, 460}}));
  auto mid = editor.annotations().parts[0].midline;
  ASSERT_EQ(mid.size(), 5u);
  EXPECT_LE(test::distance_to_ellipse(kBody, mid.front()), 1.0);
  EXPECT_LE(test::distance_to_ellipse(kBody, mid.back()), 1.0);
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();
  ASSERT_TRUE(editor.move_midline_point(2, {380, 330}));
  EXPECT_EQ(editor.annotations().parts[0].midline[2], Point2(380, 330));
  ASSERT_TRUE(editor.move_midline_point(0, {370, 150}));  // an end stays on the outline
  EXPECT_LE(test::distance_to_ellipse(kBody, editor.annotations().parts[0].midline[0]), 1.0);
  EXPECT_FALSE(editor.move_midline_point(2, {700, 100}));  // interior point outside the part
  ASSERT_TRUE(editor.insert_midline_point(1, {372, 300}));
  EXPECT_EQ(editor.annotations().parts[0].midline.size(), 6u);
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();

  // Thickness: log slider, 0.5 is k = 1.
  EXPECT_DOUBLE_EQ(editor.thickness_from_slider(0.5), 1.0);
  EXPECT_DOUBLE_EQ(editor.thickness_from_slider(0.0), 0.25);
  EXPECT_DOUBLE_EQ(editor.thickness_from_slider(1.0), 4.0);
  EXPECT_DOUBLE_EQ(editor.thickness_from_slider(2.0), 4.0);
  ASSERT_TRUE(editor.set_thickness_from_slider(0.75));
  EXPECT_DOUBLE_EQ(editor.annotations().parts[0].thickness, 2.0);
  EXPECT_NEAR(editor.slider_value(), 0.75, 1e-9);

  ASSERT_TRUE(editor.step_depth(+1));
  ASSERT_TRUE(editor.step_depth(+1));
  EXPECT_DOUBLE_EQ(editor.annotations().parts[0].depth_offset, 20.0);
  EXPECT_TRUE(editor.valid());
}

TEST(AnnotationEditor, PartsAreNamedAttachedAndTwinned) {
  AnnotationEditor editor(800, 600);
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  EXPECT_FALSE(editor.make_twin());  // the root has no twin
  ASSERT_TRUE(editor.add_part());
  EXPECT_EQ(editor.selected(), 1);
  EXPECT_EQ(editor.annotations().parts[1].name, "head");
  EXPECT_EQ(editor.annotations().parts[1].attach_to, std::optional<std::string>("body"));
  EXPECT_FALSE(editor.valid());  // the head is not traced yet
  EXPECT_FALSE(editor.make_twin());
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kHead, 100)));
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();
  ASSERT_TRUE(editor.add_part());
  EXPECT_EQ(editor.annotations().parts[2].name, "part_3");
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace({{300, 470}, {40, 70}}, 60)));
  ASSERT_TRUE(editor.make_twin());
  const PartAnnotation& twin = editor.annotations().parts[3];
  EXPECT_EQ(twin.name, "part_4");
  EXPECT_EQ(twin.mirror_of, std::optional<std::string>("part_3"));
  EXPECT_EQ(twin.attach_to, std::optional<std::string>("body"));
  EXPECT_EQ(twin.outline, editor.annotations().parts[2].outline);
  EXPECT_EQ(editor.selected(), 3);
  EXPECT_FALSE(editor.make_twin());  // a twin has no twin
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();
  const AnnotationLoadResult parsed = parse_annotations(editor.file_text());
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed.annotations->parts[3].twin, 2);
  EXPECT_EQ(parsed.annotations->parts[3].parent, 0);
  // The head's plane turns about the centre of its overlap with the body.
  const Point2 c = editor.plane_centre(1);
  EXPECT_TRUE(polygon::contains(editor.annotations().parts[0].outline, c));
  EXPECT_TRUE(polygon::contains(editor.annotations().parts[1].outline, c));
}

TEST(AnnotationEditor, UndoRestoresEveryPreviousFileByteForByte) {
  AnnotationEditor editor(800, 600);
  std::vector<std::string> files{editor.file_text()};
  auto step = [&](const EditResult& r) {
    ASSERT_TRUE(r) << r.reason;
    files.push_back(editor.file_text());
  };
  step(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  step(editor.set_plane_from_drag({360, 330}, {400, 300}));
  step(editor.add_landmark_pair({300, 300}, {420, 300}));
  step(editor.set_midline_from_stroke({{360, 185}, {360, 460}}));
  step(editor.set_thickness_from_slider(0.3));
  step(editor.step_depth(-1));
  step(editor.add_part());
  step(editor.set_outline_from_stroke(test::ellipse_trace(kHead, 100)));
  step(editor.make_twin());
  ASSERT_EQ(editor.undo_depth(), static_cast<int>(files.size()) - 1);
  for (int i = static_cast<int>(files.size()) - 2; i >= 0; --i) {
    ASSERT_TRUE(editor.undo());
    EXPECT_EQ(editor.file_text(), files[static_cast<size_t>(i)]) << "undo to step " << i;
  }
  EXPECT_FALSE(editor.undo());
  EXPECT_EQ(editor.file_text(), files[0]);
}

TEST(AnnotationEditor, AutosavesTheDraftAlwaysAndTheFileWhenValid) {
  const fs::path dir = fs::path(CS_BINARY_DIR) / "touch_ui_editor_autosave";
  fs::remove_all(dir);
  fs::create_directories(dir);
  AnnotationEditor editor(800, 600);
  editor.set_autosave_dir(dir);
  ASSERT_TRUE(editor.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  EXPECT_EQ(editor.autosave_error(), "");
  const std::string valid = editor.file_text();
  EXPECT_EQ(read_file(dir / "annotations.json"), valid);
  EXPECT_EQ(read_file(dir / "annotations.draft.json"), valid);
  ASSERT_TRUE(editor.add_part());  // untraced head: invalid
  EXPECT_FALSE(editor.valid());
  EXPECT_EQ(read_file(dir / "annotations.draft.json"), editor.file_text());
  EXPECT_EQ(read_file(dir / "annotations.json"), valid);  // the last valid one is kept
  ASSERT_TRUE(editor.undo());
  EXPECT_EQ(read_file(dir / "annotations.draft.json"), valid);
  // No temporary files are left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) (void)entry, ++files;
  EXPECT_EQ(files, 2);
  // An autosave folder that cannot be written: the edit still happens, the error is told.
  editor.set_autosave_dir(dir / "missing" / "deeper");
  ASSERT_TRUE(editor.step_depth(1));
  EXPECT_NE(editor.autosave_error(), "");
  fs::remove_all(dir);
}

TEST(AnnotationEditor, ResumesFromAFile) {
  AnnotationEditor first(800, 600);
  ASSERT_TRUE(first.set_outline_from_stroke(test::ellipse_trace(kBody, 100)));
  ASSERT_TRUE(first.add_part());
  const AnnotationLoadResult parsed = parse_annotations(first.file_text());
  ASSERT_TRUE(parsed.problems.size() > 0);  // the head is untraced; resume from the valid part
  Annotations a;
  a.width = 800;
  a.height = 600;
  a.parts.push_back(first.annotations().parts[0]);
  AnnotationEditor resumed(800, 600);
  resumed.reset(a);
  EXPECT_TRUE(resumed.valid());
  EXPECT_FALSE(resumed.can_undo());
  ASSERT_TRUE(resumed.add_part());
  EXPECT_EQ(resumed.file_text(), first.file_text());
}

}  // namespace
}  // namespace cs::ui
