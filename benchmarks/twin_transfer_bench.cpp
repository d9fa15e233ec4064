// Texture transfer between mirror twins (paper 5.2): the whole transfer for two ~3k-vertex legs,
// and the shape-context stage alone.
#include "pipeline/assembly/twin_texture_transfer.h"
#include "tests/pipeline/assembly/twin_fixtures.h"

#include <benchmark/benchmark.h>

namespace {

using cs::testing::Similarity;

cs::TwinSide far_leg(int target_triangles) {
  const Similarity motion{0.4, 0.85, {150, 80}};
  std::vector<Eigen::Vector2d> outline;
  for (const auto& p : cs::testing::leg_outline()) {
    // A slight bend about the hip, then a similarity.
    const double depth = std::max(0.0, 600.0 - p.y()) / 180.0;
    const Eigen::Vector2d hip(370, 600);
    const Eigen::Vector2d xy = hip + Eigen::Rotation2Dd(0.15 * depth * depth) * (p - hip);
    outline.push_back(motion.apply({xy.x(), xy.y(), 0}).head<2>());
  }
  return cs::testing::make_twin(outline, motion.apply({370, 600, 0}).head<2>(), target_triangles);
}

void BM_TwinTransfer3k(benchmark::State& state) {
  const cs::TwinSide near = cs::testing::make_twin(cs::testing::leg_outline(), {370, 600}, 3000);
  const cs::TwinSide far = far_leg(2900);
  for (auto _ : state) {
    const cs::TwinTransfer t = cs::transfer_twin_texture(near, far);
    if (!t.ok()) state.SkipWithError(t.error.c_str());
    benchmark::DoNotOptimize(t.far_coords.data());
  }
  state.counters["near_vertices"] = static_cast<double>(near.mesh.V.rows());
  state.counters["far_vertices"] = static_cast<double>(far.mesh.V.rows());
}
BENCHMARK(BM_TwinTransfer3k)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();

void BM_InnerDistanceShapeContext(benchmark::State& state) {
  const cs::OutlineSamples s = cs::sample_closed_outline(cs::testing::leg_outline(), {370, 600},
                                                         static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Eigen::MatrixXd h =
        cs::inner_distance_shape_contexts(s.points, cs::inner_distances(s.points));
    benchmark::DoNotOptimize(h.data());
  }
}
BENCHMARK(BM_InnerDistanceShapeContext)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly();

}  // namespace
