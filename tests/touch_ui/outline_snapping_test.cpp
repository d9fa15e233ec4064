// Outline snapping: a sloppy finger trace around a drawn ellipse lands on the ellipse.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "tests/touch_ui/touch_ui_test_util.h"
#include "touch_ui/annotation_editor.h"
#include "touch_ui/outline_snapping.h"

namespace cs::ui {
namespace {

struct Stats {
  double median = 0, p95 = 0, max = 0;
};
Stats distances(const test::DrawnEllipse& e, const std::vector<Point2>& pts) {
  std::vector<double> d;
  for (const Point2& p : pts) d.push_back(test::distance_to_ellipse(e, p));
  std::sort(d.begin(), d.end());
  Stats s;
  s.median = d[d.size() / 2];
  s.p95 = d[static_cast<size_t>(0.95 * (d.size() - 1))];
  s.max = d.back();
  return s;
}

TEST(OutlineSnapping, SloppyTraceAroundADrawnEllipseLandsWithinTwoPixels) {
  const test::CreatureDrawing drawing = test::make_creature_drawing();
  // Only the body ellipse, so that no other contour is inside the band.
  cv::Mat img(600, 800, CV_8UC3, cv::Scalar(245, 248, 250));
  test::draw_ellipse(img, drawing.body, cv::Scalar(80, 180, 90));
  const test::DrawnEllipse& e = drawing.body;
  // 12 px off in waves, 5% too large: well inside a 30 px band, far outside 2 px.
  const std::vector<Point2> trace = test::ellipse_trace(e, 90, 12.0, 1.05, 0.3);
  ASSERT_GT(distances(e, trace).median, 5.0);

  OutlineSnapper snapper(img, {}, SnapOptions{});
  const std::vector<Point2> snapped = snapper.snap(trace);
  ASSERT_GT(snapped.size(), 300u);
  const Stats s = distances(e, snapped);
  std::printf("snapped to the drawn ellipse: median %.2f px, p95 %.2f px, max %.2f px\n", s.median,
              s.p95, s.max);
  EXPECT_LE(s.median, 1.5);
  EXPECT_LE(s.p95, 2.0);
  EXPECT_LE(s.max, 3.0);

  // Deterministic.
  EXPECT_EQ(snapper.snap(trace), snapped);

  // Through the editor (simplified, closed, simple) it stays on the ellipse.
  AnnotationEditor editor(800, 600);
  ASSERT_TRUE(editor.set_outline_from_stroke(snapped)) << editor.why_invalid();
  const Stats o = distances(e, editor.annotations().parts[0].outline);
  EXPECT_LE(o.p95, 2.0);
  EXPECT_TRUE(editor.valid()) << editor.why_invalid();
}

TEST(OutlineSnapping, TracesInsideOutsideAndEitherWayRoundLandOnTheEllipse) {
  const test::DrawnEllipse e{{400, 300}, {250, 180}};
  cv::Mat img(600, 800, CV_8UC3, cv::Scalar(245, 248, 250));
  test::draw_ellipse(img, e, cv::Scalar(200, 120, 60));
  const OutlineSnapper snapper(img);
  for (double scale : {0.94, 1.06})
    for (bool clockwise : {false, true}) {
      std::vector<Point2> trace = test::ellipse_trace(e, 70, 8.0, scale, 2.0, 3);
      if (clockwise) std::reverse(trace.begin(), trace.end());
      const Stats s = distances(e, snapper.snap(trace));
      EXPECT_LE(s.median, 1.5) << scale << " " << clockwise;
      EXPECT_LE(s.p95, 2.0) << scale << " " << clockwise;
    }
}

TEST(OutlineSnapping, WithoutContoursTheSuggestedOutlinePullsTheTrace) {
  // Blank paper, but a suggested outline (the ellipse): the trace lands on the suggestion.
  const cv::Mat blank(600, 800, CV_8UC3, cv::Scalar(245, 248, 250));
  const test::DrawnEllipse e{{400, 300}, {200, 150}};
  const std::vector<Point2> suggestion = test::ellipse_trace(e, 400);
  const std::vector<Point2> trace = test::ellipse_trace(e, 80, 10.0, 1.04, 1.0);
  OutlineSnapper snapper(blank, suggestion);
  const Stats s = distances(e, snapper.snap(trace));
  EXPECT_LE(s.median, 1.0);
  EXPECT_LE(s.p95, 2.0);

  // Without the suggestion, nothing pulls: the trace stays where the finger went.
  OutlineSnapper plain(blank);
  EXPECT_GT(distances(e, plain.snap(trace)).median, 4.0);
}

TEST(OutlineSnapping, SuggestionFromTheDrawingAndBadTraces) {
  const test::CreatureDrawing drawing = test::make_creature_drawing();
  const OutlineSnapper snapper = OutlineSnapper::with_suggestion(drawing.bgr);
  // The cost is low on the drawn contours, high on the paper.
  EXPECT_LT(snapper.cost().at<float>(330, 140), 0.3f);  // body's left edge, u = 140
  EXPECT_GT(snapper.cost().at<float>(50, 50), 0.9f);
  // Degenerate traces come back unchanged, never crash.
  const std::vector<Point2> two{{10, 10}, {20, 20}};
  EXPECT_EQ(snapper.snap(two), two);
  EXPECT_TRUE(snapper.snap({}).empty());
  const std::vector<Point2> nan{{1, 1}, {std::nan(""), 3}, {5, 5}, {9, 1}};
  EXPECT_NO_THROW(snapper.snap(nan));
  const std::vector<Point2> outside{{-500, -500}, {-400, -500}, {-400, -400}, {-500, -400}};
  EXPECT_EQ(snapper.snap(outside).size() >= 3, true);
  // An empty drawing: no snapping at all.
  OutlineSnapper none(cv::Mat{});
  const std::vector<Point2> square{{10, 10}, {50, 10}, {50, 50}, {10, 50}};
  EXPECT_EQ(none.snap(square), square);
}

}  // namespace
}  // namespace cs::ui
