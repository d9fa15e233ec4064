// Interactive modelling of one part (issue 2): build from scratch, move a landmark or the
// midline (targets only), rotate the plane. Oblique spheroid with two landmark pairs and a
// midline; the argument is the requested vertex count (about 2,000 and 8,000). Nine repetitions,
// medians reported; on a shared machine compare instruction counts (callgrind) as well.
#include "pipeline/modeling/auto_orientation.h"
#include "pipeline/modeling/model_part.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <benchmark/benchmark.h>

namespace {

using cs::PartModeler;

cs::ModelPartOptions options_for(int vertices) {
  cs::ModelPartOptions o;
  o.triangulation.target_triangles = vertices;  // #V of the closed part is close to #F per side
  return o;
}

const cs::PartInput& input() {
  static const cs::PartInput in =
      cs::testing::spheroid_part_input(cs::testing::Spheroid::oblique(40, 20), true, true);
  return in;
}

void BM_BuildPartFromScratch(benchmark::State& state) {
  const cs::ModelPartOptions o = options_for(static_cast<int>(state.range(0)));
  long vertices = 0;
  for (auto _ : state) {
    PartModeler m(o);
    if (!m.build(input())) state.SkipWithError(m.error().c_str());
    vertices = static_cast<long>(m.model().mesh.V.rows());
    benchmark::DoNotOptimize(m.model().mesh.V.data());
  }
  state.counters["vertices"] = static_cast<double>(vertices);
}

// The same build on one thread (Concurrency::kSerial): what a fully loaded machine
// gives, and the work the second thread takes off the critical path.
void BM_BuildPartFromScratchOneThread(benchmark::State& state) {
  cs::ModelPartOptions o = options_for(static_cast<int>(state.range(0)));
  o.fibermesh.concurrency = cs::Concurrency::kSerial;
  for (auto _ : state) {
    PartModeler m(o);
    if (!m.build(input())) state.SkipWithError(m.error().c_str());
    benchmark::DoNotOptimize(m.model().mesh.V.data());
  }
}

void BM_MoveLandmark(benchmark::State& state) {
  PartModeler m(options_for(static_cast<int>(state.range(0))));
  if (!m.build(input())) state.SkipWithError(m.error().c_str());
  auto landmarks = input().landmarks;
  const int factorizations = m.factorization_count();
  double step = 0.5;
  for (auto _ : state) {
    landmarks[0].first.x() += step;
    landmarks[0].second.x() += step;
    step = -step;
    if (!m.move_landmarks(landmarks)) state.SkipWithError("move_landmarks failed");
  }
  if (m.factorization_count() != factorizations) state.SkipWithError("refactorised");
  state.counters["vertices"] = static_cast<double>(m.model().mesh.V.rows());
}

void BM_MoveMidline(benchmark::State& state) {
  PartModeler m(options_for(static_cast<int>(state.range(0))));
  if (!m.build(input())) state.SkipWithError(m.error().c_str());
  auto midline = input().midline;
  double step = 0.5;
  for (auto _ : state) {
    for (size_t i = 1; i + 1 < midline.size(); ++i) midline[i].x() += step;
    step = -step;
    if (!m.move_midline(midline)) state.SkipWithError("move_midline failed");
  }
  state.counters["vertices"] = static_cast<double>(m.model().mesh.V.rows());
}

void BM_RotatePlane(benchmark::State& state) {
  PartModeler m(options_for(static_cast<int>(state.range(0))));
  if (!m.build(input())) state.SkipWithError(m.error().c_str());
  cs::SymmetryOrientation o = input().orientation;
  double step = 2 * M_PI / 180;
  for (auto _ : state) {
    o.angle_rad += step;
    step = -step;
    if (!m.set_orientation(o)) state.SkipWithError(m.error().c_str());
  }
  state.counters["vertices"] = static_cast<double>(m.model().mesh.V.rows());
}

// "auto": estimating the plane from the two landmark pairs (a modeler built at angle 0 first,
// as the CLI does), ending with the part built at the estimated orientation.
void BM_AutoOrientation(benchmark::State& state) {
  const cs::ModelPartOptions o = options_for(static_cast<int>(state.range(0)));
  cs::PartInput in = input();
  in.orientation = cs::SymmetryOrientation{};
  PartModeler m(o);
  if (!m.build(in)) state.SkipWithError(m.error().c_str());
  int evaluations = 0;
  for (auto _ : state) {
    const cs::AutoOrientationResult r = cs::estimate_symmetry_orientation(m, in.landmarks);
    if (!r.ok()) state.SkipWithError(r.error.c_str());
    evaluations = r.evaluations;
  }
  state.counters["evaluations"] = evaluations;
  state.counters["vertices"] = static_cast<double>(m.model().mesh.V.rows());
}

// The modeller runs independent steps on two threads: "Time" is wall-clock time (what the user
// waits), "CPU" the whole process's CPU time (both threads).
#define CS_MODELING_BENCH(fn)         \
  BENCHMARK(fn)                       \
      ->Arg(2000)                     \
      ->Arg(8000)                     \
      ->Unit(benchmark::kMillisecond) \
      ->UseRealTime()                 \
      ->MeasureProcessCPUTime()       \
      ->Repetitions(9)                \
      ->ReportAggregatesOnly(true)

CS_MODELING_BENCH(BM_BuildPartFromScratch);
CS_MODELING_BENCH(BM_BuildPartFromScratchOneThread);
CS_MODELING_BENCH(BM_MoveLandmark);
CS_MODELING_BENCH(BM_MoveMidline);
CS_MODELING_BENCH(BM_RotatePlane);
BENCHMARK(BM_AutoOrientation)
    ->Arg(2000)
    ->Arg(8000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
