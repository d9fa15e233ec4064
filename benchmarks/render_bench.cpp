// Offscreen rendering speed on whatever EGL gives (llvmpipe on CI machines): one 20k-triangle
// textured mesh at 512 x 512, and the full three-view preview. Wall time (llvmpipe renders on
// its own threads). Run with --benchmark_repetitions=5 and quote medians.
#include "pipeline/export/preview_image.h"
#include "render/gles_mesh_renderer.h"
#include "tests/render/test_meshes.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace cs;

MeshRenderer* renderer() {
  static std::unique_ptr<MeshRenderer> instance = [] {
    auto r = render::make_gles_mesh_renderer();
    if (!r) {
      std::fprintf(stderr, "no renderer: %s\n", r.error().message.c_str());
      return std::unique_ptr<MeshRenderer>();
    }
    return std::move(*r);
  }();
  return instance.get();
}

// 100 rings x 100 segments: 19,800 triangles, a 1024^2 texture.
const TexturedMesh& sphere_20k() {
  static const TexturedMesh mesh = render::testing::lat_long_sphere(
      {256, 256, 0}, 200, 100, 100, render::testing::smooth_texture({1024, 1024}));
  return mesh;
}

void BM_Render20kTriangles512(benchmark::State& state) {
  MeshRenderer* r = renderer();
  if (r == nullptr) {
    state.SkipWithError("no EGL renderer");
    return;
  }
  const TexturedMesh& mesh = sphere_20k();
  const MeshCamera camera = orbit_camera(mesh.mesh, {512, 512}, {.yaw_degrees = 30});
  MeshRenderOptions options;
  options.shading = MeshShading::kHeadlight;
  for (auto _ : state) {
    PipelineExpected<MeshRender> out = r->render(mesh, camera, options);
    if (!out)
      state.SkipWithError(out.error().message.c_str());
    else
      benchmark::DoNotOptimize(out->image.data);
  }
  state.counters["triangles"] = static_cast<double>(mesh.num_faces());
}
BENCHMARK(BM_Render20kTriangles512)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Preview20kTriangles(benchmark::State& state) {
  MeshRenderer* r = renderer();
  if (r == nullptr) {
    state.SkipWithError("no EGL renderer");
    return;
  }
  const TexturedMesh& mesh = sphere_20k();
  for (auto _ : state) {
    PipelineExpected<cv::Mat> preview = compose_preview(*r, mesh);
    if (!preview)
      state.SkipWithError(preview.error().message.c_str());
    else
      benchmark::DoNotOptimize(preview->data);
  }
}
BENCHMARK(BM_Preview20kTriangles)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PreviewSpot(benchmark::State& state) {
  MeshRenderer* r = renderer();
  const std::filesystem::path spot = "/work/shared/testdata/spot";
  std::string error;
  const TexturedMesh mesh = render::testing::read_textured_obj(
      (spot / "spot.obj").string(), (spot / "spot_texture.png").string(), 300.0, error);
  if (r == nullptr || !error.empty()) {
    state.SkipWithError(r == nullptr ? "no EGL renderer" : error.c_str());
    return;
  }
  for (auto _ : state) {
    PipelineExpected<cv::Mat> preview = compose_preview(*r, mesh);
    if (!preview)
      state.SkipWithError(preview.error().message.c_str());
    else
      benchmark::DoNotOptimize(preview->data);
  }
  state.counters["triangles"] = static_cast<double>(mesh.num_faces());
}
BENCHMARK(BM_PreviewSpot)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
