// Filament printing figures (issue #7): quantise + paint a 20k-triangle toy, slice it with
// the PrusaSlicer CLI and the shipped profile, and stream the sliced G-code to the simulated
// Marlin printer through the fake USB backend. Report medians:
//   filament_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "firmware_host/pipeline_worker.h"
#include "pipeline/export/print_transform.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_3mf_writer.h"
#include "pipeline/print/mmu_painting.h"
#include "pipeline/print/prusa_slicer.h"
#include "printer_link/marlin_streamer.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "printer_link/sim/marlin_simulator.h"
#include "tests/pipeline/print/generated_toy.h"

namespace {

constexpr int kCells = 41;  // 6 * 2 * 41 * 41 = 20172 triangles
constexpr double kHeightMm = 40;

const cs::TexturedMesh& toy() {
  static const cs::TexturedMesh mesh = cs::testing::make_toy_cube(kCells, 256);
  return mesh;
}
const cs::PrintTransform& transform() {
  static const cs::PrintTransform t = cs::print_transform(toy().mesh.V, {kHeightMm, {125, 105}});
  return t;
}

void BM_Quantise20k(benchmark::State& state) {
  cs::FilamentQuantisationOptions o;
  o.mm_per_unit = transform().scale;
  for (auto _ : state) {
    auto q = cs::quantise_to_filaments(toy(), cs::testing::toy_filaments(), o);
    benchmark::DoNotOptimize(q.face_filament.data());
  }
  state.counters["triangles"] = toy().num_faces();
}
BENCHMARK(BM_Quantise20k)->Unit(benchmark::kMillisecond);

void BM_QuantiseAndPaint20k(benchmark::State& state) {
  cs::FilamentQuantisationOptions o;
  o.mm_per_unit = transform().scale;
  cs::MmuPaintingOptions p;
  p.mm_per_unit = transform().scale;
  int split = 0;
  for (auto _ : state) {
    auto q = cs::quantise_to_filaments(toy(), cs::testing::toy_filaments(), o);
    auto painting = cs::paint_filaments(toy(), cs::testing::toy_filaments(), q, p);
    split = painting.split_faces;
    benchmark::DoNotOptimize(painting.face_code.data());
  }
  state.counters["triangles"] = toy().num_faces();
  state.counters["split_faces"] = split;
}
BENCHMARK(BM_QuantiseAndPaint20k)->Unit(benchmark::kMillisecond);

std::filesystem::path bench_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("cs_filament_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string painted_model() {
  static const std::string path = [] {
    cs::FilamentQuantisationOptions o;
    o.mm_per_unit = transform().scale;
    cs::MmuPaintingOptions p;
    p.mm_per_unit = transform().scale;
    auto q = cs::quantise_to_filaments(toy(), cs::testing::toy_filaments(), o);
    auto painting = cs::paint_filaments(toy(), cs::testing::toy_filaments(), q, p);
    const std::string model = (bench_dir() / "toy.3mf").string();
    cs::write_mmu_3mf(model, cs::to_print_frame(toy().mesh, transform()), painting.face_code);
    return model;
  }();
  return path;
}

cs::SliceRequest slice_request() {
  cs::SliceRequest r;
  r.executable = "/usr/bin/prusa-slicer";
  r.model_3mf = painted_model();
  r.profile_ini =
      std::string(CS_SOURCE_DIR) + "/printer_link/profiles/creatureshop_marlin_mmu5.ini";
  r.output_gcode = (bench_dir() / "toy.gcode").string();
  return r;
}

void BM_Slice20k(benchmark::State& state) {
  if (::access("/usr/bin/prusa-slicer", X_OK) != 0) {
    state.SkipWithError("prusa-slicer not installed");
    return;
  }
  const cs::SliceRequest r = slice_request();
  cs::SliceResult result;
  for (auto _ : state) {
    result = cs::slice_with_prusa_slicer(r);
    if (result.outcome != cs::SliceResult::kSliced) {
      state.SkipWithError(result.message.c_str());
      return;
    }
  }
  state.counters["tool_changes"] = result.stats.tool_changes;
  state.counters["print_min"] = result.stats.print_time_s / 60;
  state.counters["filament_g"] = result.stats.total_filament_g;
  state.counters["gcode_lines"] = static_cast<double>(result.stats.command_lines);
}
BENCHMARK(BM_Slice20k)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The worker's paint stage on the 20k toy (fork, read creature_print.obj + texture: the toy in
// printer millimetres, as the build writes it; quantise, paint,
// painted.3mf), without (0) and with (1) the filament preview (the helper process: EGL on
// llvmpipe here, two 480 px panels, PNG). run_build around it: a stand-in `creatureshop` that
// copies the toy in and a stand-in slicer that exits at once (a few ms each, in both).
void BM_PaintStage20k(benchmark::State& state) {
  const std::filesystem::path dir = bench_dir() / "paint_stage";
  static const bool written = [&] {
    std::filesystem::create_directories(dir / "model");
    std::ofstream(dir / "creatureshop") << "#!/bin/sh\ncp " << (dir / "model").string()
                                        << "/* \"$7/\"\necho solid > \"$7/creature.3mf\"\n";
    std::ofstream(dir / "slicer") << "#!/bin/sh\nexit 1\n";
    for (const char* f : {"creatureshop", "slicer"})
      std::filesystem::permissions(dir / f, std::filesystem::perms::owner_all);
    cs::TexturedMesh printable = toy();  // the build's printable toy: mm, z up, on the plate
    printable.mesh = cs::to_print_frame(toy().mesh, transform());
    return cs::write_textured_obj(printable, {}, (dir / "model/creature_print.obj").string())
        .has_value();
  }();
  if (!written) {
    state.SkipWithError("cannot write the toy");
    return;
  }
  cs::kiosk::BuildRequest r;
  r.command = (dir / "creatureshop").string();
  r.drawing = r.annotations = "unused";
  r.out_dir = (dir / "build").string();
  r.print_height_mm = kHeightMm;
  cs::kiosk::FilamentSliceRequest f;
  for (const cs::Filament& filament : cs::testing::toy_filaments())
    f.filaments.push_back({filament.name, filament.srgb});
  f.slicer = (dir / "slicer").string();
  f.render_preview = state.range(0) != 0;
  r.filament = f;
  for (auto _ : state) {
    const cs::kiosk::BuildResult result = cs::kiosk::run_build(r);
    if (result.stage != "slice" || !result.warnings.empty()) {
      state.SkipWithError((result.stage + ": " + result.message +
                           (result.warnings.empty() ? "" : result.warnings[0]))
                              .c_str());
      return;
    }
  }
}
BENCHMARK(BM_PaintStage20k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Streams the sliced toy (sliced once) to the simulator with no execution time: the
// host + fake USB + simulator protocol overhead per line.
void BM_StreamSlicedJob(benchmark::State& state) {
  const cs::SliceRequest r = slice_request();
  if (!std::filesystem::exists(r.output_gcode) &&
      cs::slice_with_prusa_slicer(r).outcome != cs::SliceResult::kSliced) {
    state.SkipWithError("could not slice the toy");
    return;
  }
  std::ifstream in(r.output_gcode);
  std::stringstream text;
  text << in.rdbuf();
  const cs::printer::GcodeProgram program = cs::printer::parse_gcode(text.str());
  for (auto _ : state) {
    cs::printer::MarlinSimulatorOptions so;
    so.command_time = std::chrono::microseconds(0);
    cs::printer::MarlinSimulator sim(so);
    auto fake = std::make_shared<cs::printer::FakePrinter>("127.0.0.1", sim.port());
    cs::printer::FakeUsbBackend backend;
    backend.add_printer(fake);
    auto device = backend.open(backend.enumerate().at(0)).value();
    cs::printer::MarlinStreamer streamer;
    const auto p = streamer.run(*device, program);
    if (p.state != cs::printer::StreamState::kDone) {
      state.SkipWithError(p.message.c_str());
      return;
    }
  }
  state.counters["lines"] = static_cast<double>(program.commands.size());
  state.counters["lines_per_s"] = benchmark::Counter(static_cast<double>(program.commands.size()),
                                                     benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StreamSlicedJob)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
