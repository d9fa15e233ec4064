// creatureshop build (contract cli.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/obj_io.h"
#include "pipeline/io/report_writer.h"
#include "pipeline/mesh/mesh_checks.h"

namespace cs::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BuildArgs {
  fs::path image, annotations, out;
  double print_height_mm = 80.0;
  int texture_size = 2048;
  bool inpaint = true;
  int threads = 1;
  bool quiet = false;
};

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

bool parse_number(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

// Returns the problems (exit status 2) as "creatureshop build: what" lines.
std::vector<std::string> parse_args(int argc, char** argv, BuildArgs& a) {
  std::vector<std::string> problems;
  for (int i = 1; i < argc; ++i) {
    const std::string opt = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        problems.push_back(opt + " needs a value");
        return nullptr;
      }
      return argv[++i];
    };
    if (opt == "--image") {
      if (const char* v = value()) a.image = v;
    } else if (opt == "--annotations") {
      if (const char* v = value()) a.annotations = v;
    } else if (opt == "--out") {
      if (const char* v = value()) a.out = v;
    } else if (opt == "--print-height-mm") {
      if (const char* v = value()) {
        if (!parse_number(v, a.print_height_mm) || a.print_height_mm < 5 ||
            a.print_height_mm > 1000)
          problems.push_back("--print-height-mm must be a number from 5 to 1000");
      }
    } else if (opt == "--texture-size") {
      if (const char* v = value()) {
        double t = 0;
        if (!parse_number(v, t) || t != std::floor(t) || t < 64 || t > 16384)
          problems.push_back("--texture-size must be a whole number from 64 to 16384");
        else
          a.texture_size = static_cast<int>(t);
      }
    } else if (opt == "--threads") {
      if (const char* v = value()) {
        double t = 0;
        if (!parse_number(v, t) || t != std::floor(t) || t < 1 || t > 256)
          problems.push_back("--threads must be a whole number from 1 to 256");
        else
          a.threads = static_cast<int>(t);
      }
    } else if (opt == "--no-inpaint") {
      a.inpaint = false;
    } else if (opt == "--quiet") {
      a.quiet = true;
    } else {
      problems.push_back("unknown option '" + opt + "'");
    }
  }
  if (a.image.empty()) problems.push_back("--image DRAWING.png is required");
  if (a.annotations.empty()) problems.push_back("--annotations ANNOTATIONS.json is required");
  if (a.out.empty()) problems.push_back("--out DIR is required");
  return problems;
}

}  // namespace

int run_build(int argc, char** argv) {
  const auto t_total = Clock::now();
  BuildArgs args;
  if (const auto problems = parse_args(argc, argv, args); !problems.empty()) {
    for (const auto& p : problems) std::fprintf(stderr, "creatureshop build: %s\n", p.c_str());
    return 2;
  }

  // Stage: load. Every problem with the input is reported before anything is written.
  auto t = Clock::now();
  std::vector<std::string> input_problems;
  const DrawingImage image = load_drawing(args.image);
  if (!image.ok()) input_problems.push_back(args.image.string() + ": " + image.error);
  AnnotationLoadOptions load_options;
  if (image.ok()) load_options.drawing_size = Eigen::Vector2i(image.pixels.cols, image.pixels.rows);
  const AnnotationLoadResult loaded = load_annotations(args.annotations, load_options);
  for (const auto& p : loaded.problems)
    input_problems.push_back(format_problem(args.annotations.string(), p));
  if (!input_problems.empty()) {
    for (const auto& p : input_problems) std::fprintf(stderr, "%s\n", p.c_str());
    return 2;
  }
  const Annotations& annotations = *loaded.annotations;
  const double load_ms = ms_since(t);

  // Stage: model.
  t = Clock::now();
  const CreatureBuild built = build_creature(annotations);
  const double model_ms = ms_since(t);
  if (!built.ok()) {
    std::fprintf(stderr, "creatureshop build: stage %s failed: %s\n", built.failed_stage.c_str(),
                 built.error.c_str());
    return 1;
  }

  BuildReport report;
  for (size_t i = 0; i < built.parts.size(); ++i) {
    const PartResult& p = built.parts[i];
    const PartAnnotation& a = annotations.parts[i];
    ReportPart rp;
    rp.name = p.name;
    rp.plane = p.plane;
    rp.vertices = static_cast<int>(p.mesh.V.rows());
    rp.mirrored_from = p.mirrored_from;
    rp.orientation_source = p.orientation_estimated                                  ? "auto"
                            : a.symmetry.kind == SymmetryAnnotation::Kind::kExplicit ? "annotation"
                            : a.parent >= 0                                          ? "inherited"
                                                                                     : "default";
    rp.auto_asymmetry_px = p.auto_asymmetry_px;
    rp.silhouette_constraints = p.silhouette_constraints;
    rp.landmark_constraints = p.landmark_constraints;
    rp.midline_constraints = p.midline_constraints;
    rp.checks = p.checks;
    if (!rp.checks.closed || !rp.checks.manifold || rp.checks.self_intersections > 0 ||
        rp.checks.volume <= 0) {
      std::fprintf(stderr,
                   "creatureshop build: stage model failed: part \"%s\" is not a valid solid "
                   "(closed %d, manifold %d, %lld intersecting face pairs, volume %.1f); try a "
                   "smoother outline or a smaller thickness\n",
                   p.name.c_str(), rp.checks.closed, rp.checks.manifold,
                   rp.checks.self_intersections, rp.checks.volume);
      return 1;
    }
    report.parts.push_back(rp);
  }
  report.warnings = built.warnings;

  // Stage: texture and assemble (paper 4.3, 5.2).
  t = Clock::now();
  const AssembledCreature assembled = assemble_creature(annotations, built);
  const double assemble_ms = ms_since(t);
  if (!assembled.ok()) {
    std::fprintf(stderr, "creatureshop build: stage assemble failed: %s\n",
                 assembled.error.c_str());
    return 1;
  }
  report.warnings.insert(report.warnings.end(), assembled.warnings.begin(),
                         assembled.warnings.end());
  std::vector<NamedMesh> objects{{"creature", assembled.mesh}};
  for (const char* missing :
       {"creature.mtl", "creature_texture.png", "creature.3mf", "creature.glb", "preview.png"})
    report.warnings.push_back(std::string(missing) +
                              " not written: texturing and export are not built yet");
  if (!args.inpaint)
    report.warnings.push_back("--no-inpaint: inpainting is not built yet either way");

  // Stage: export. Temporary files first; the report is renamed last, so its presence means the
  // run succeeded.
  t = Clock::now();
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) {
    std::fprintf(stderr, "creatureshop build: stage export failed: %s: %s\n", args.out.c_str(),
                 ec.message().c_str());
    return 1;
  }
  const fs::path obj_path = args.out / "creature.obj", report_path = args.out / "report.json";
  const fs::path obj_tmp = temporary_path_for(obj_path);
  if (std::string err = write_file_atomically(obj_tmp, obj_text(objects)); !err.empty()) {
    std::fprintf(stderr, "creatureshop build: stage export failed: %s\n", err.c_str());
    return 1;
  }
  const ObjReadResult written = read_obj(obj_tmp);
  if (!written.error.empty()) {
    fs::remove(obj_tmp, ec);
    std::fprintf(stderr, "creatureshop build: stage export failed: %s\n", written.error.c_str());
    return 1;
  }
  report.mesh = check_mesh(written.mesh);
  report.objects = written.objects;
  const double export_ms = ms_since(t);
  report.timings_ms = {
      {"load", load_ms},         {"model", model_ms},   {"texture", assembled.texture_ms},
      {"assemble", assemble_ms - assembled.texture_ms}, {"export", export_ms},
      {"total", ms_since(t_total)}};
  const fs::path report_tmp = temporary_path_for(report_path);
  std::string err = write_file_atomically(report_tmp, report_json(report));
  if (err.empty()) err = commit_temporary(obj_tmp, obj_path);
  if (err.empty()) err = commit_temporary(report_tmp, report_path);
  if (!err.empty()) {
    fs::remove(obj_tmp, ec);
    fs::remove(report_tmp, ec);
    std::fprintf(stderr, "creatureshop build: stage export failed: %s\n", err.c_str());
    return 1;
  }
  if (!args.quiet) {
    std::printf("creatureshop build: %zu part(s), %d vertices, %d faces, closed=%s -> %s\n",
                built.parts.size(), report.mesh.vertices, report.mesh.faces,
                report.mesh.closed ? "yes" : "no", args.out.c_str());
    for (const auto& w : report.warnings) std::printf("  warning: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace cs::cli
