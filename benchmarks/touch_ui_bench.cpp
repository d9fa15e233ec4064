// Touch UI on llvmpipe (issue #5): the latency from a scripted touch to the end of the frame that
// shows it, and the annotate screen's frame rate while a finger traces and the live model
// re-models the part, both on the offscreen 1920 x 1080 display with 4x MSAA (as the goldens).
// Each figure is a median over the run (counters), the runs are repeated and Google Benchmark
// prints the median of the repetitions.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "touch_ui/gl/touch_ui.h"
#include "ui_fixtures.h"

namespace cs::touch_ui {
namespace {

using namespace std::chrono_literals;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A finger going round the pig's body on the annotate screen, one move every `step_ms`.
std::string trace_script(int moves, int step_ms) {
  const cv::Mat drawing = testing::pig_drawing();
  ui::AnnotateController layout_of(ui::ScreenConfig{}, drawing, drawing.cols, drawing.rows);
  const ui::DrawingViewport vp = layout_of.viewport();
  std::ostringstream s;
  s << "0 wait annotate\n";
  int64_t t = 500;
  for (int i = 0; i <= moves; ++i) {
    const double a = 2 * 3.14159265 * i / (moves + 8);
    const Eigen::Vector2d p = vp.to_screen({250 + 185 * std::cos(a), 190 + 105 * std::sin(a)});
    s << t << (i == 0 ? " down 0 " : " move 0 ") << std::lround(p.x()) << " " << std::lround(p.y())
      << "\n";
    t += step_ms;
  }
  s << t << " up 0\n";
  return s.str();
}

std::unique_ptr<TouchUi> annotate_ui(const std::string& script, bool live_model, double max_fps,
                                     int samples) {
  TouchUiOptions o;
  o.display_options = {1920, 1080, samples};
  o.input_options.script = *kiosk::parse_touch_script(script, "bench.touch");
  o.live_model = live_model;
  o.max_fps = max_fps;
  auto ui = TouchUi::create(o);
  if (!ui) return nullptr;
  kiosk::SessionView view;
  view.drawing = testing::pig_drawing_path();
  (*ui)->set_view(view);
  (*ui)->show(kiosk::SessionState::kAnnotate, "");
  return std::move(*ui);
}

// Touch to photon (well, to the end of the frame): moves every 100 ms, the display at 60 Hz.
// Argument: MSAA samples of the frame (4 as the goldens, 0 none).
void BM_TouchToFrameLatency(benchmark::State& state) {
  double latency = 0;
  size_t samples = 0;
  for (auto _ : state) {
    auto ui = annotate_ui(trace_script(30, 100), false, 60, static_cast<int>(state.range(0)));
    if (!ui) {
      state.SkipWithError("no touch UI (EGL?)");
      return;
    }
    while (ui->next_action(200ms) != kiosk::UiAction::kEnd) {
    }
    ui->wait_frames(2, 2000ms);
    const std::vector<double> l = ui->input_latencies_ms();
    latency = median(l);
    samples = l.size();
  }
  state.counters["latency_ms_median"] = latency;
  state.counters["touches"] = static_cast<double>(samples);
}
BENCHMARK(BM_TouchToFrameLatency)
    ->Arg(4)
    ->Arg(0)
    ->Iterations(1)
    ->Repetitions(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Frame rate of the annotate screen with the live 3D view: frames drawn as fast as the CPU
// allows while a finger traces (a move every 16 ms) and the live model keeps re-modelling.
// Arguments: live model on (1) or off (0), MSAA samples.
void BM_AnnotateFrameRate(benchmark::State& state) {
  const bool live = state.range(0) != 0;
  double fps = 0, frame_ms = 0;
  for (auto _ : state) {
    auto ui = annotate_ui(trace_script(250, 16), live, 1000, static_cast<int>(state.range(1)));
    if (!ui) {
      state.SkipWithError("no touch UI (EGL?)");
      return;
    }
    ui->wait_frames(3, 5000ms);  // past the start-up frames
    std::vector<double> intervals;
    auto previous = std::chrono::steady_clock::now();
    const auto until = previous + 3s;
    while (std::chrono::steady_clock::now() < until) {
      if (!ui->wait_frames(1, 2000ms)) break;
      const auto now = std::chrono::steady_clock::now();
      intervals.push_back(std::chrono::duration<double, std::milli>(now - previous).count());
      previous = now;
    }
    frame_ms = median(intervals);
    fps = frame_ms > 0 ? 1000.0 / frame_ms : 0;
  }
  state.counters["frame_ms_median"] = frame_ms;
  state.counters["fps_median"] = fps;
}
BENCHMARK(BM_AnnotateFrameRate)
    ->Args({1, 4})
    ->Args({0, 4})
    ->Args({1, 0})
    ->Iterations(1)
    ->Repetitions(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One annotate frame drawn and finished (glFinish) on the offscreen display, without TouchUi:
// the render cost alone. Argument: which layers (0 all, 1 without the drawing image, 2 without the
// overlays, 3 without the live mesh), MSAA samples.
void BM_DrawAnnotateFrame(benchmark::State& state) {
  auto display = create_display("offscreen", {1920, 1080, static_cast<int>(state.range(1))});
  if (!display) {
    state.SkipWithError(display.error().message.c_str());
    return;
  }
  auto screens = Screens::create(ui::ScreenConfig{});
  if (!screens) {
    state.SkipWithError(screens.error().message.c_str());
    return;
  }
  const cv::Mat drawing = testing::pig_drawing();
  const int variant = static_cast<int>(state.range(0));
  if (variant != 1) (*screens)->set_drawing(drawing);
  if (variant != 3) (*screens)->set_live_mesh(testing::ellipsoid(460, 252, 95, 85, 60, 48, 96));
  ui::AnnotateController controller(ui::ScreenConfig{}, drawing, drawing.cols, drawing.rows,
                                    testing::pig_annotations());
  FrameModel m;
  m.state = kiosk::SessionState::kAnnotate;
  m.layout = controller.layout();
  if (variant != 2) m.annotations = controller.live_annotations();
  m.annotate = controller.view();
  for (int warm = 0; warm < 2; ++warm) {  // glyphs rasterised, textures resident
    (void)(*display)->begin_frame();
    (*screens)->draw(m, 1920, 1080);
    (void)(*display)->end_frame();
  }
  for (auto _ : state) {
    (void)(*display)->begin_frame();
    (*screens)->draw(m, 1920, 1080);
    (void)(*display)->end_frame();
    m.time_s += 1.0 / 60;
  }
}
BENCHMARK(BM_DrawAnnotateFrame)
    ->ArgsProduct({{0, 1, 2, 3}, {4, 0}})
    ->MinTime(2.0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace cs::touch_ui
