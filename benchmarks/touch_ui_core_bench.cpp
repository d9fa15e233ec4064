// The annotate screen's costs on the render thread (touch events, the snap at the end of an
// outline trace) and the live model's worker time, on the generated 800 x 600 creature drawing.
#include <benchmark/benchmark.h>

#include "tests/touch_ui/touch_ui_test_util.h"
#include "touch_ui/annotate_controller.h"
#include "touch_ui/live_model.h"

namespace {

using namespace cs;
using namespace cs::ui;

const test::CreatureDrawing& drawing() {
  static const test::CreatureDrawing d = test::make_creature_drawing();
  return d;
}

// Snapping a sloppy 90-point trace of the body (band: half a finger on the default screen).
void BM_SnapOutline(benchmark::State& state) {
  const OutlineSnapper snapper = OutlineSnapper::with_suggestion(drawing().bgr);
  AnnotateController c(ScreenConfig{}, cv::Mat{}, 800, 600);
  OutlineSnapper banded = snapper;
  banded.set_band_px(7.5 * ScreenConfig{}.px_per_mm() / c.viewport().scale);
  const std::vector<Point2> trace = test::ellipse_trace(drawing().body, 90, 6.0, 1.03, 0.2);
  for (auto _ : state) benchmark::DoNotOptimize(banded.snap(trace));
}
BENCHMARK(BM_SnapOutline)->Unit(benchmark::kMillisecond);

// A whole outline gesture's lift: close, snap, simplify, validate, commit (render thread).
void BM_OutlineLift(benchmark::State& state) {
  AnnotateController c(ScreenConfig{}, drawing().bgr, 800, 600);
  const std::vector<Point2> trace = test::ellipse_trace(drawing().body, 90, 6.0, 1.03, 0.2);
  for (auto _ : state) {
    state.PauseTiming();
    const Eigen::Vector2d s0 = c.viewport().to_screen(trace[0]);
    c.handle({TouchPoint::Phase::kDown, 0, s0.x(), s0.y(), 0});
    for (const Point2& p : trace) {
      const Eigen::Vector2d s = c.viewport().to_screen(p);
      c.handle({TouchPoint::Phase::kMove, 0, s.x(), s.y(), 0});
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize(c.handle({TouchPoint::Phase::kUp, 0, s0.x(), s0.y(), 0}));
    state.PauseTiming();
    c.editor().undo();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_OutlineLift)->Unit(benchmark::kMillisecond);

// One finger move during a plane drag: live annotations and the rotated circle updated.
void BM_PlaneDragMove(benchmark::State& state) {
  AnnotateController c(ScreenConfig{}, cv::Mat{}, 800, 600);
  c.editor().set_outline_from_stroke(test::ellipse_trace(drawing().body, 100));
  c.set_tool(Tool::kPlane);
  const Eigen::Vector2d a = c.viewport().to_screen(drawing().body.centre);
  c.handle({TouchPoint::Phase::kDown, 0, a.x(), a.y(), 0});
  int k = 0;
  for (auto _ : state) {
    const double dx = 20 + (k++ % 50);
    benchmark::DoNotOptimize(c.handle({TouchPoint::Phase::kMove, 0, a.x() + dx, a.y() - 10, 0}));
    benchmark::DoNotOptimize(c.view());
  }
}
BENCHMARK(BM_PlaneDragMove)->Unit(benchmark::kMicrosecond);

// The live view's modelling of the body (worker thread): the delay from a request to its mesh.
void BM_LiveModelBody(benchmark::State& state) {
  AnnotationEditor e(800, 600);
  e.set_outline_from_stroke(test::ellipse_trace(drawing().body, 100));
  const PartInput in = *live_part_input(e.annotations(), 0);
  for (auto _ : state) {
    PartModeler m(live_model_options());
    benchmark::DoNotOptimize(m.build(in));
  }
}
BENCHMARK(BM_LiveModelBody)->Unit(benchmark::kMillisecond);

// What the render thread pays to ask for a new live mesh.
void BM_LiveModelRequest(benchmark::State& state) {
  AnnotationEditor e(800, 600);
  e.set_outline_from_stroke(test::ellipse_trace(drawing().body, 100));
  LiveModel live;
  for (auto _ : state) {
    benchmark::DoNotOptimize(live.request(e.annotations(), 0));
    benchmark::DoNotOptimize(live.take_result());
  }
}
BENCHMARK(BM_LiveModelRequest)->Unit(benchmark::kMicrosecond);

}  // namespace
