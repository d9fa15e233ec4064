// Surface inpainting on a 20k-vertex character with ~10% of its area ill-textured and a 1024^2
// atlas (issue #4): whole-run wall time (the CPU column is the whole process's CPU time, all
// threads), and each phase's wall time as counters (discs, search, vote, Poisson; seconds per
// run), with CPU voting (the argument is the thread count: InpaintOptions::threads,
// CpuDiscVoter) and with EGL voting; and the vote phase alone, EGL against CPU on the same
// voting problems.
#include "pipeline/texture/inpaint_surface.h"
#include "render/disc_voting_egl.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <string>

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

// The character's atlas keeps its bottom quarter free for the target charts.
InpaintOptions character_options() {
  InpaintOptions options;
  options.free_rect = cv::Rect(0, 768, 1024, 256);
  return options;
}

// Each phase's seconds in the last run, as counters.
void report_phases(benchmark::State& state, const InpaintStats& last) {
  state.counters["discs_s"] = last.discs_s;
  state.counters["search_s"] = last.search_s;
  state.counters["vote_s"] = last.vote_s;
  state.counters["poisson_s"] = last.poisson_s + last.parameterization_s;
  state.counters["iterations"] = last.iterations;
}

void BM_InpaintCharacter(benchmark::State& state) {
  const TexturedMesh& holed = character();
  InpaintOptions options = character_options();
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
  report_phases(state, last);
}
BENCHMARK(BM_InpaintCharacter)
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);  // repetitions from --benchmark_repetitions (issue #4's figures: 5)

// The EGL voter for the binary, or null after marking `state` skipped with the reason.
cs::render::EglDiscVoter* egl_voter_or_skip(benchmark::State& state) {
  static auto voter = cs::render::EglDiscVoter::create();
  if (!voter) {
    state.SkipWithError(voter.error().message.c_str());
    return nullptr;
  }
  return voter->get();
}

// The same run with the default voting, on GLES 3 through EGL (llvmpipe here).
void BM_InpaintCharacterEgl(benchmark::State& state) {
  cs::render::EglDiscVoter* egl = egl_voter_or_skip(state);
  if (!egl) return;
  const TexturedMesh& holed = character();
  InpaintOptions options = character_options();
  InpaintStats last;
  for (auto _ : state) {
    const InpaintResult r = inpaint_surface(holed, options, egl);
    benchmark::DoNotOptimize(r.mesh.texture.data);
    last = r.stats;
    if (last.voter != "egl") state.SkipWithError(("voted on " + last.voter).c_str());
  }
  report_phases(state, last);
}
BENCHMARK(BM_InpaintCharacterEgl)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(false);

// Votes every problem of a run with both backends and times each, wall and process CPU time (the
// latter counts llvmpipe's threads); the run continues on the CPU votes, so both see the same
// problems.
class TimingVoter final : public DiscVoter {
 public:
  explicit TimingVoter(DiscVoter& egl) : egl_(egl) {}
  std::string name() const override { return "cpu"; }
  PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) override {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const double c0 = process_cpu_s();
    VoteResult gpu;
    if (!egl_.vote(problem, gpu)) failed = true;
    const auto t1 = Clock::now();
    const double c1 = process_cpu_s();
    PipelineExpected<void> ok = cpu_.vote(problem, result);
    const auto t2 = Clock::now();
    const double c2 = process_cpu_s();
    egl_s += std::chrono::duration<double>(t1 - t0).count();
    cpu_s += std::chrono::duration<double>(t2 - t1).count();
    egl_cpu_s += c1 - c0;
    cpu_cpu_s += c2 - c1;
    ++votes;
    return ok;
  }
  static double process_cpu_s() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double egl_s = 0, cpu_s = 0, egl_cpu_s = 0, cpu_cpu_s = 0;
  int votes = 0;
  bool failed = false;

 private:
  DiscVoter& egl_;
  CpuDiscVoter cpu_;
};

// The vote phase of the run, EGL and CPU: seconds per run (all its votes) as counters, wall
// and process CPU time.
void BM_VotePhaseEglVsCpu(benchmark::State& state) {
  cs::render::EglDiscVoter* egl = egl_voter_or_skip(state);
  if (!egl) return;
  const TexturedMesh& holed = character();
  InpaintOptions options = character_options();
  double egl_s = 0, cpu_s = 0, egl_cpu_s = 0, cpu_cpu_s = 0;
  int votes = 0;
  for (auto _ : state) {
    TimingVoter voter(*egl);
    const InpaintResult r = inpaint_surface(holed, options, &voter);
    benchmark::DoNotOptimize(r.mesh.texture.data);
    if (voter.failed) state.SkipWithError("an EGL vote failed");
    egl_s = voter.egl_s;
    cpu_s = voter.cpu_s;
    egl_cpu_s = voter.egl_cpu_s;
    cpu_cpu_s = voter.cpu_cpu_s;
    votes = voter.votes;
  }
  state.counters["egl_vote_s"] = egl_s;
  state.counters["cpu_vote_s"] = cpu_s;
  state.counters["egl_vote_cpu_time_s"] = egl_cpu_s;
  state.counters["cpu_vote_cpu_time_s"] = cpu_cpu_s;
  state.counters["votes"] = votes;
}
BENCHMARK(BM_VotePhaseEglVsCpu)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(false);

}  // namespace
