// The whole build of a 7-part character at about 20k vertices, without inpainting or file export
// (issue #3): build_creature + assemble_creature on the generated ground-truth creature (body,
// head, two mirror pairs of legs, tail; tests/pipeline/assembly/ground_truth_creature.h). Also the
// union and junction smoothing alone (cs::union_parts on the positioned parts), and two
// 20k-triangle spheres unioned, the reference figure for CGAL here.
//
// Run with --benchmark_repetitions is not needed: every benchmark repeats 5 times and reports the
// median. Times are wall clock ("Time") and process CPU ("CPU"); the counters give the stage
// times of the last run in ms and the 1-minute load average when it ended (the machine is shared).
#include "pipeline/assemble_creature.h"
#include "pipeline/assembly/union_parts.h"
#include "pipeline/build_creature.h"
#include "tests/pipeline/assembly/ground_truth_creature.h"

#include <benchmark/benchmark.h>

#include <fstream>

namespace {

// Per side of a part; the seven closed parts then sum to about 20k vertices.
constexpr int kTargetTriangles = 3000;

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0;
  in >> one;
  return one;
}

cs::BuildOptions build_options() {
  cs::BuildOptions o;
  o.modeling.triangulation.target_triangles = kTargetTriangles;
  return o;
}

const cs::testing::GroundTruthCreature& creature() {
  static const cs::testing::GroundTruthCreature c = [] {
    cs::testing::CreatureOptions options;
    options.ears = false;  // the 7-part character
    return cs::testing::ground_truth_creature(options);
  }();
  return c;
}

long part_vertices(const cs::CreatureBuild& b) {
  long n = 0;
  for (const auto& p : b.parts) n += static_cast<long>(p.mesh.V.rows());
  return n;
}

void BM_WholeBuild7Parts(benchmark::State& state) {
  if (!creature().ok()) return state.SkipWithError(creature().error.c_str());
  long vertices = 0, solid_vertices = 0;
  double texture_ms = 0, union_ms = 0, smooth_ms = 0;
  for (auto _ : state) {
    const cs::CreatureBuild built = cs::build_creature(creature().annotations, build_options());
    if (!built.ok()) return state.SkipWithError(built.error.c_str());
    const cs::AssembledCreature a =
        cs::assemble_creature(creature().annotations, creature().drawing, built);
    if (!a.ok()) return state.SkipWithError(a.error.c_str());
    vertices = part_vertices(built);
    solid_vertices = static_cast<long>(a.textured.mesh.V.rows());
    texture_ms = a.texture_ms;
    union_ms = a.union_ms;
    smooth_ms = a.smooth_ms;
    benchmark::DoNotOptimize(a.textured.mesh.V.data());
  }
  state.counters["part_vertices"] = static_cast<double>(vertices);
  state.counters["solid_vertices"] = static_cast<double>(solid_vertices);
  state.counters["texture_ms"] = texture_ms;
  state.counters["union_ms"] = union_ms;
  state.counters["smooth_ms"] = smooth_ms;
  state.counters["load1"] = load_average();
}

void BM_UnionAndSmoothing7Parts(benchmark::State& state) {
  if (!creature().ok()) return state.SkipWithError(creature().error.c_str());
  const cs::CreatureBuild built = cs::build_creature(creature().annotations, build_options());
  if (!built.ok()) return state.SkipWithError(built.error.c_str());
  std::vector<cs::PartSurface> parts;
  for (const auto& p : built.parts) {
    cs::PartSurface s;
    s.name = p.name;
    s.mesh = p.mesh;
    s.coords = p.mesh.V.leftCols<2>();  // stand-in texture coordinates: the drawing position
    parts.push_back(std::move(s));
  }
  cs::UnionResult u;
  for (auto _ : state) {
    u = cs::union_parts(parts);
    if (!u.ok()) return state.SkipWithError(u.error.c_str());
    benchmark::DoNotOptimize(u.mesh.V.data());
  }
  state.counters["part_vertices"] = static_cast<double>(part_vertices(built));
  state.counters["union_ms"] = u.union_ms;
  state.counters["smooth_ms"] = u.smooth_ms;
  state.counters["coords_ms"] = u.coords_ms;
  state.counters["smoothed"] = u.smoothed ? 1 : 0;
  state.counters["load1"] = load_average();
}

// Two overlapping spheres of 19,880 triangles each (71 rings x 142 segments).
void BM_UnionTwoSpheres20kTriangles(benchmark::State& state) {
  cs::testing::Spheroid a;
  a.center = {0, 0, 0};
  a.long_semi_axis = a.short_semi_axis = 100;
  cs::testing::Spheroid b = a;
  b.center = {120, 30, 20};
  std::vector<cs::PartSurface> parts(2);
  parts[0].name = "a";
  parts[0].mesh = cs::testing::spheroid_mesh(a, 71, 142);
  parts[1].name = "b";
  parts[1].mesh = cs::testing::spheroid_mesh(b, 71, 142);
  for (auto& p : parts) p.coords = p.mesh.V.leftCols<2>();
  cs::UnionPartsOptions options;
  options.remesh_iterations = 0;
  options.smoothing_iterations = 0;
  cs::UnionResult u;
  for (auto _ : state) {
    u = cs::union_parts(parts, options);
    if (!u.ok()) return state.SkipWithError(u.error.c_str());
    benchmark::DoNotOptimize(u.mesh.V.data());
  }
  state.counters["triangles_each"] = static_cast<double>(parts[0].mesh.F.rows());
  state.counters["union_ms"] = u.union_ms;  // the CGAL corefinement alone
  state.counters["coords_ms"] = u.coords_ms;
  state.counters["load1"] = load_average();
}

BENCHMARK(BM_WholeBuild7Parts)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_UnionAndSmoothing7Parts)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_UnionTwoSpheres20kTriangles)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace
