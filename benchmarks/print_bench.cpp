// make_printable (issue #15): the printable-toy stage on real examples and on the 20k-vertex
// generated creature, each built once (build_creature + assemble_creature, no inpainting) and
// then made printable for FDM in every repetition. Target: <= 2 s at 20k vertices (2 cores).
//   print_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters: vertices of the union, tipping angle, plinth (0/1) and the thinnest wall after.
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/io/annotations.h"
#include "pipeline/io/image_io.h"
#include "pipeline/print/make_printable.h"
#include "tests/pipeline/assembly/ground_truth_creature.h"

#include <benchmark/benchmark.h>

#include <map>
#include <string>

namespace {

struct Case {
  cs::AssembledCreature assembled;
  std::vector<cs::PrintablePart> parts;
  std::string error;
};

Case assemble(const cs::Annotations& annotations, const cv::Mat& drawing,
              const cs::BuildOptions& options = {}) {
  Case c;
  const cs::CreatureBuild built = cs::build_creature(annotations, options);
  if (!built.ok()) return {{}, {}, built.error};
  c.assembled = cs::assemble_creature(annotations, drawing, built);
  if (!c.assembled.ok()) c.error = c.assembled.error;
  for (const auto& p : annotations.parts) c.parts.push_back({p.name, p.parent});
  return c;
}

Case from_files(const std::string& image, const std::string& annotations) {
  const cs::DrawingImage drawing = cs::load_drawing(image);
  if (!drawing.ok()) return {{}, {}, drawing.error};
  cs::AnnotationLoadOptions o;
  o.drawing_size = Eigen::Vector2i(drawing.pixels.cols, drawing.pixels.rows);
  const cs::AnnotationLoadResult loaded = cs::load_annotations(annotations, o);
  if (!loaded.annotations) return {{}, {}, "annotations refused: " + annotations};
  return assemble(*loaded.annotations, drawing.pixels);
}

const Case& example(const std::string& name) {
  static std::map<std::string, Case> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  const std::string src = CS_SOURCE_DIR;
  Case c;
  if (name == "pig") {
    c = from_files(src + "/examples/pig/drawing.png", src + "/examples/pig/annotations.json");
  } else if (name == "boy" || name == "candy_corn") {
    const std::string dir =
        src + "/../shared/testdata/amateur-drawings/" + (name == "boy" ? "char1" : "char3");
    c = from_files(dir + "/texture.png", dir + "/annotations.json");
  } else {
    const cs::testing::GroundTruthCreature gt = cs::testing::ground_truth_creature({});
    cs::BuildOptions o;
    o.modeling.triangulation.target_triangles = 3000;  // about 20k vertices in the union
    c = gt.ok() ? assemble(gt.annotations, gt.drawing, o) : Case{{}, {}, gt.error};
  }
  return cache.emplace(name, std::move(c)).first->second;
}

void BM_MakePrintable(benchmark::State& state, const std::string& name) {
  const Case& c = example(name);
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  cs::PrintableToy toy;
  for (auto _ : state) {
    toy = cs::make_printable(c.assembled.textured, c.assembled.face_part, c.parts);
    if (!toy.ok()) return state.SkipWithError(toy.error.c_str());
  }
  state.counters["vertices"] = static_cast<double>(c.assembled.textured.mesh.V.rows());
  state.counters["tipping_deg"] = toy.report.tipping_angle_deg;
  state.counters["plinth"] = toy.report.plinth ? 1 : 0;
  state.counters["min_wall_mm"] = toy.report.min_wall_after_mm;
}

const bool registered = [] {
  for (const char* name : {"generated", "pig", "boy", "candy_corn"})
    benchmark::RegisterBenchmark((std::string("BM_MakePrintable/") + name).c_str(),
                                 [name](benchmark::State& state) { BM_MakePrintable(state, name); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
  return true;
}();

}  // namespace
