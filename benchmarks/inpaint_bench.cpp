// Surface inpainting on a 20k-vertex character with ~10% of its area ill-textured and a 1024^2
// atlas (issue #4): whole-run wall time (the CPU column is the whole process's CPU time, all
// threads), and each phase's wall time as counters (discs, search, vote, Poisson; seconds per
// run). CPU voting. The argument is the thread count (InpaintOptions::threads, CpuDiscVoter).
#include "pipeline/texture/inpaint_surface.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <benchmark/benchmark.h>

namespace {

using namespace cs;
using namespace cs::testing;

const TexturedMesh& character() {
  static const TexturedMesh holed = [] {
    // 6 * 58^2 + 2 = 20186 vertices.
    cv::Rect free_rect;
    TexturedMesh m =
        bake(creature_shape(cube_sphere(58, 1.0), 160), spots(40, 11), 1024, 256, &free_rect);
    cut_hole(m, {0, 0, 144}, 118);
    return m;
  }();
  return holed;
}

void BM_InpaintCharacter(benchmark::State& state) {
  const TexturedMesh& holed = character();
  InpaintOptions options;
  options.free_rect = cv::Rect(0, 768, 1024, 256);
  options.threads = static_cast<int>(state.range(0));
  CpuDiscVoter cpu(options.threads);
  InpaintStats last;
  for (auto _ : state) {
    const InpaintResult r = inpaint_surface(holed, options, &cpu);
    benchmark::DoNotOptimize(r.mesh.texture.data);
    last = r.stats;
  }
  state.counters["vertices"] = static_cast<double>(holed.mesh.V.rows());
  state.counters["area_pct"] = 100 * last.inpainted_fraction;
  state.counters["discs_s"] = last.discs_s;
  state.counters["search_s"] = last.search_s;
  state.counters["vote_s"] = last.vote_s;
  state.counters["poisson_s"] = last.poisson_s + last.parameterization_s;
  state.counters["iterations"] = last.iterations;
}
BENCHMARK(BM_InpaintCharacter)
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);  // repetitions from --benchmark_repetitions (issue #4's figures: 5)

}  // namespace
