// Time of each exporter on a 20k-triangle textured solid with a 1024^2 atlas, written to a
// folder under the build tree (PNG encoding included: every writer embeds or writes the atlas).
#include "pipeline/export/write_3mf.h"
#include "pipeline/export/write_glb.h"
#include "pipeline/export/write_textured_obj.h"
#include "textured_test_mesh.h"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

namespace {

namespace fs = std::filesystem;

const cs::TexturedMesh& bench_mesh() {
  static const cs::TexturedMesh mesh = [] {
    cs::testing::EllipsoidSpec spec;
    spec.rings = 79;
    spec.segments = 128;  // 2 * 128 * 78 = 19968 triangles
    spec.texture_size = 1024;
    return cs::testing::textured_ellipsoid(spec);
  }();
  return mesh;
}

fs::path bench_dir() {
  const fs::path dir =
      fs::path(CS_BINARY_DIR) / "bench_outputs" / ("export_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

void BM_WriteTexturedObj(benchmark::State& state) {
  const fs::path file = bench_dir() / "creature.obj";
  for (auto _ : state) {
    const auto written = cs::write_textured_obj(bench_mesh(), {}, file);
    if (!written) state.SkipWithError(written.error().message.c_str());
  }
  state.counters["triangles"] = bench_mesh().num_faces();
  state.counters["bytes"] = static_cast<double>(fs::file_size(file));
}

void BM_Write3mf(benchmark::State& state) {
  const fs::path file = bench_dir() / "creature.3mf";
  for (auto _ : state) {
    const auto written = cs::write_3mf(bench_mesh(), {}, file);
    if (!written) state.SkipWithError(written.error().message.c_str());
  }
  state.counters["triangles"] = bench_mesh().num_faces();
  state.counters["bytes"] = static_cast<double>(fs::file_size(file));
}

void BM_WriteGlb(benchmark::State& state) {
  const fs::path file = bench_dir() / "creature.glb";
  for (auto _ : state) {
    const auto written = cs::write_glb(bench_mesh(), {}, file);
    if (!written) state.SkipWithError(written.error().message.c_str());
  }
  state.counters["triangles"] = bench_mesh().num_faces();
  state.counters["bytes"] = static_cast<double>(fs::file_size(file));
}

BENCHMARK(BM_WriteTexturedObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Write3mf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGlb)->Unit(benchmark::kMillisecond);

}  // namespace
