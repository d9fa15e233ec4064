// Texturing one ~20k-vertex part (paper 4.3): harmonic map, texel visibility, mirroring.
#include "pipeline/texture/texture_atlas.h"
#include "pipeline/texture/texture_part.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <benchmark/benchmark.h>

namespace {

// 19,802 vertices, 39,600 faces; radius 300 px in an 800 x 700 drawing; plane at 40 degrees.
const cs::testing::SpherePart& part() {
  static const cs::testing::SpherePart p =
      cs::testing::sphere_part({400, 350, 0}, 300, 40, 100, 200, 0.01);
  return p;
}

void BM_TexturePart(benchmark::State& state) {
  const auto& p = part();
  for (auto _ : state) {
    const cs::TexturedPart t = cs::texture_part(p.mesh, p.plane, p.mirror, p.constraints, 800, 700);
    benchmark::DoNotOptimize(t.corner_coords.data());
  }
  state.counters["vertices"] = static_cast<double>(p.mesh.V.rows());
}
BENCHMARK(BM_TexturePart)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_HarmonicTextureCoords(benchmark::State& state) {
  const auto& p = part();
  for (auto _ : state) {
    const auto h = cs::harmonic_texture_coords(p.mesh, p.constraints);
    benchmark::DoNotOptimize(h.coords.data());
  }
}
BENCHMARK(BM_HarmonicTextureCoords)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_TexelVisibility(benchmark::State& state) {
  const auto& p = part();
  const auto h = cs::harmonic_texture_coords(p.mesh, p.constraints);
  for (auto _ : state) {
    const auto v = cs::texel_visibility(p.mesh, h.coords, 800, 700);
    benchmark::DoNotOptimize(v.visible.data());
  }
}
BENCHMARK(BM_TexelVisibility)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_PackTextureAtlas(benchmark::State& state) {
  const auto& p = part();
  const cs::TexturedPart t = cs::texture_part(p.mesh, p.plane, p.mirror, p.constraints, 800, 700);
  const cv::Mat drawing(700, 800, CV_8UC3, cv::Scalar(200, 180, 160));
  for (auto _ : state) {
    const auto a = cs::pack_texture_atlas_corners(p.mesh, t.corner_coords, t.ill_textured, drawing);
    benchmark::DoNotOptimize(a.textured.uv.data());
  }
}
BENCHMARK(BM_PackTextureAtlas)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
