// creatureshop build (contract cli.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "pipeline/assemble_creature.h"
#include "pipeline/assembly/position_parts.h"
#include "pipeline/build_creature.h"
#include "pipeline/export/preview_image.h"
#include "pipeline/export/print_transform.h"
#include "pipeline/export/write_3mf.h"
#include "pipeline/export/write_glb.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/obj_io.h"
#include "pipeline/io/report_writer.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/print/make_printable.h"
#include "pipeline/texture/inpaint_surface.h"
#include "render/disc_voting_egl.h"
#include "render/gles_mesh_renderer.h"

namespace cs::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BuildArgs {
  fs::path image, annotations, out;
  double print_height_mm = 80.0;
  PrinterProfile printer = PrinterProfile::kFdm;
  fs::path icc_profile;
  std::optional<double> colour_boost;
  int texture_size = 2048;
  bool inpaint = true;
  int threads = 1;
  bool quiet = false;
};

// Share of the surface area on faces flagged ill-textured.
double ill_textured_area_fraction(const TexturedMesh& m) {
  double ill = 0, total = 0;
  for (Eigen::Index f = 0; f < m.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)),
                          c = m.mesh.V.row(m.mesh.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    total += area;
    if (static_cast<size_t>(f) < m.ill_textured.size() && m.ill_textured[static_cast<size_t>(f)])
      ill += area;
  }
  return total > 0 ? ill / total : 0.0;
}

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
        // At least 60 mm: no toy then fits the small-parts cylinder (57.1 mm deep) whole.
        if (!parse_number(v, a.print_height_mm) || a.print_height_mm < 60 ||
            a.print_height_mm > 100)
          problems.push_back("--print-height-mm must be a number from 60 to 100");
      }
    } else if (opt == "--printer") {
      if (const char* v = value()) {
        if (const auto p = parse_printer_profile(v))
          a.printer = *p;
        else
          problems.push_back("--printer must be fdm, polyjet or binder-jet");
      }
    } else if (opt == "--icc-profile") {
      if (const char* v = value()) a.icc_profile = v;
    } else if (opt == "--colour-boost") {
      if (const char* v = value()) {
        double b = 0;
        if (!parse_number(v, b) || b < 0 || b > 1)
          problems.push_back("--colour-boost must be a number from 0 to 1");
        else
          a.colour_boost = b;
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

// The printable toy (issue #15) from the finished creature: what every printed and shown file
// but creature.obj is made of.
PrintableToy printable_toy(const BuildArgs& args, const Annotations& annotations,
                           const std::vector<int>& face_part, const TexturedMesh& creature) {
  MakePrintableOptions o;
  o.printer = args.printer;
  o.print_height_mm = args.print_height_mm;
  o.icc_profile = args.icc_profile;
  o.colour_boost = args.colour_boost;
  std::vector<PrintablePart> parts;
  for (const PartAnnotation& p : annotations.parts) parts.push_back({p.name, p.parent});
  const bool labelled = static_cast<Eigen::Index>(face_part.size()) == creature.mesh.F.rows();
  return make_printable(creature, labelled ? face_part : std::vector<int>{}, parts, o);
}

// preview.png: the creature's views, then the printed toy on its base.
PipelineExpected<cv::Mat> preview_with_toy(MeshRenderer& renderer, const TexturedMesh& creature,
                                           const TexturedMesh& toy) {
  PipelineExpected<cv::Mat> preview = compose_preview(renderer, creature);
  if (!preview) return preview;
  PreviewOptions toy_options;
  PreviewView printed;
  printed.label = "Printed toy";
  printed.orbit.yaw_degrees = 30;
  printed.orbit.pitch_degrees = 20;
  toy_options.views = {printed};
  TexturedMesh standing = toy;
  standing.mesh.V = print_to_view_frame(toy.mesh.V);
  const PipelineExpected<cv::Mat> toy_panel = compose_preview(renderer, standing, toy_options);
  if (!toy_panel || toy_panel->rows != preview->rows) return preview;
  cv::hconcat(*preview, *toy_panel, *preview);
  return preview;
}

// The drawing and its annotations (stage load). Every problem with the input is reported before
// anything is written: false once they are printed.
struct BuildInputs {
  DrawingImage image;
  AnnotationLoadResult loaded;
};

bool load_inputs(const BuildArgs& args, BuildInputs& in) {
  std::vector<std::string> input_problems;
  in.image = load_drawing(args.image);
  const DrawingImage& image = in.image;
  if (!image.ok()) input_problems.push_back(args.image.string() + ": " + image.error);
  AnnotationLoadOptions load_options;
  if (image.ok()) load_options.drawing_size = Eigen::Vector2i(image.pixels.cols, image.pixels.rows);
  in.loaded = load_annotations(args.annotations, load_options);
  for (const auto& p : in.loaded.problems)
    input_problems.push_back(format_problem(args.annotations.string(), p));
  if (!input_problems.empty()) {
    for (const auto& p : input_problems) std::fprintf(stderr, "%s\n", p.c_str());
    return false;
  }
  return true;
}

// The report's entry of every modelled part; false (message printed) at the first part that
// is not a valid solid.
bool report_parts(const Annotations& annotations, const CreatureBuild& built, BuildReport& report) {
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
    if (i < built.placements.size())
      rp.placement = {to_string(built.placements[i].rule), built.placements[i].dz};
    for (const PartFallback& f : p.fallbacks)
      rp.fallbacks.push_back({"model", f.step, f.weakens_annotation});
    if (i < built.placements.size())
      for (const std::string& step : built.placements[i].fallbacks)
        rp.fallbacks.push_back({"position", step, true});
    if (!is_valid_solid(rp.checks)) {
      // The fallback ladder ends in a valid solid or an error: this is an internal bug.
      std::fprintf(stderr,
                   "creatureshop build: stage model failed: internal error: part \"%s\" is not a "
                   "valid solid after its repairs (closed %d, manifold %d, %lld intersecting face "
                   "pairs, volume %.1f)\n",
                   p.name.c_str(), rp.checks.closed, rp.checks.manifold,
                   rp.checks.self_intersections, rp.checks.volume);
      return false;
    }
    report.parts.push_back(rp);
  }
  return true;
}

// Stage inpaint (paper 5.1): the surface no view of the drawing shows, or (--no-inpaint) the
// assembled creature as it is. Fills report.inpaint and adds the warnings.
TexturedMesh inpaint_creature(const BuildArgs& args, const AssembledCreature& assembled,
                              double ill_fraction, BuildReport& report,
                              double& inpainted_fraction) {
  TexturedMesh creature;
  if (args.inpaint) {
    InpaintOptions inpaint_options;
    inpaint_options.free_rect = assembled.atlas.reserved;
    inpaint_options.threads = args.threads;
    // Voting on GLES 3 through EGL by default; without a context (or float render targets) it
    // runs on the CPU and the report says why. The voter's context goes before the preview's.
    std::unique_ptr<DiscVoter> voter;
    if (ill_fraction > 0) {
      if (auto egl = render::EglDiscVoter::create()) {
        voter = std::move(*egl);
      } else {
        report.warnings.push_back("inpainting: no EGL voting (" + egl.error().message +
                                  "); voting on the CPU");
        voter = std::make_unique<CpuDiscVoter>(args.threads);
      }
    }
    InpaintResult inpainted = inpaint_surface(assembled.textured, inpaint_options, voter.get());
    creature = std::move(inpainted.mesh);
    inpainted_fraction = inpainted.stats.inpainted_fraction;
    const InpaintStats& st = inpainted.stats;
    report.inpaint = ReportInpaint{st.voter,
                                   st.target_texels,
                                   st.scales,
                                   st.iterations,
                                   st.parameterization_s * 1e3,
                                   st.discs_s * 1e3,
                                   st.search_s * 1e3,
                                   st.vote_s * 1e3,
                                   st.poisson_s * 1e3};
    report.warnings.insert(report.warnings.end(), inpainted.warnings.begin(),
                           inpainted.warnings.end());
  } else {
    creature = assembled.textured;
    if (ill_fraction > 0)
      report.warnings.push_back("--no-inpaint: the unseen surface keeps its mirrored pixels");
  }
  return creature;
}

// The printable toy's report and warnings, and a warning when the toy is not a clean solid.
void report_printable(const PrintableToy& printable, BuildReport& report) {
  report.print = printable.report;
  report.warnings.insert(report.warnings.end(), printable.warnings.begin(),
                         printable.warnings.end());
  const MeshChecks toy_checks = check_mesh(printable.toy.mesh);
  if (!toy_checks.closed || !toy_checks.manifold || toy_checks.self_intersections > 0)
    report.warnings.push_back(
        "print: the printable toy is not a clean solid (closed " +
        std::to_string(toy_checks.closed) + ", manifold " + std::to_string(toy_checks.manifold) +
        ", " + std::to_string(toy_checks.self_intersections) + " intersecting face pairs)");
}

int fail_export(const std::string& what) {
  std::fprintf(stderr, "creatureshop build: stage export failed: %s\n", what.c_str());
  return 1;
}

// Stage export: creature.obj (read back for the report's mesh checks), creature_print.obj,
// creature.3mf and creature.glb. Each file is written under a temporary name and renamed into
// place. Returns the exit status (0, or 1 with the message printed).
int write_models(const BuildArgs& args, const TexturedMesh& creature, const TexturedMesh& toy,
                 BuildReport& report) {
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) {
    std::fprintf(stderr, "creatureshop build: stage export failed: %s: %s\n", args.out.c_str(),
                 ec.message().c_str());
    return 1;
  }
  const fs::path obj_path = args.out / "creature.obj";
  if (const auto obj = write_textured_obj(creature, {}, obj_path); !obj)
    return fail_export(obj.error().message);
  const PipelineExpected<ObjMesh> written = read_obj(obj_path);
  if (!written) return fail_export(written.error().message);
  report.mesh = check_mesh(written->mesh);
  report.objects = written->objects;
  if (const auto print_obj =
          write_textured_obj(toy, {false, "creature_print"}, args.out / "creature_print.obj");
      !print_obj)
    return fail_export(print_obj.error().message);
  if (const auto package = write_3mf(toy, {}, args.out / "creature.3mf"); !package)
    return fail_export(package.error().message);
  if (const auto glb = write_glb(toy, {}, args.out / "creature.glb"); !glb)
    return fail_export(glb.error().message);
  return 0;
}

// Stage preview: preview.png (offscreen EGL; without a device the build still succeeds, and the
// report says so).
void write_preview(const fs::path& out, const TexturedMesh& creature, const TexturedMesh& toy,
                   BuildReport& report) {
  render::register_mesh_renderers();
  PipelineExpected<std::unique_ptr<MeshRenderer>> renderer = create_mesh_renderer("egl");
  if (!renderer) {
    report.warnings.push_back("preview.png not written: no EGL device: " +
                              renderer.error().message);
  } else {
    const PipelineExpected<cv::Mat> preview = preview_with_toy(**renderer, creature, toy);
    if (!preview) {
      report.warnings.push_back("preview.png not written: " + preview.error().message);
    } else if (const auto png = write_preview_png(out / "preview.png", *preview); !png) {
      report.warnings.push_back("preview.png not written: " + png.error().message);
    }
  }
}

// report.json, renamed into place last, so that its presence means the run succeeded. Returns
// the exit status (0, or 1 with the message printed).
int write_report(const fs::path& report_path, const BuildReport& report) {
  const fs::path report_tmp = temporary_path_for(report_path);
  PipelineExpected<void> written = write_file_atomically(report_tmp, report_json(report));
  if (written) written = commit_temporary(report_tmp, report_path);
  if (!written) {
    std::error_code ec;
    fs::remove(report_tmp, ec);
    return fail_export(written.error().message);
  }
  return 0;
}

}  // namespace

int run_build(int argc, char** argv) {
  const auto t_total = Clock::now();
  BuildArgs args;
  if (const auto problems = parse_args(argc, argv, args); !problems.empty()) {
    for (const auto& p : problems) std::fprintf(stderr, "creatureshop build: %s\n", p.c_str());
    return 2;
  }

  // Stage: load.
  auto t = Clock::now();
  BuildInputs inputs;
  if (!load_inputs(args, inputs)) return 2;
  const DrawingImage& image = inputs.image;
  const Annotations& annotations = *inputs.loaded.annotations;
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
  if (!report_parts(annotations, built, report)) return 1;
  report.warnings = built.warnings;

  // Stage: texture and assemble (paper 4.3, 5.2).
  t = Clock::now();
  AssembleOptions assemble_options;
  assemble_options.atlas.max_edge = args.texture_size;
  // Inpainting packs its charts with gaps and keeps them at the drawing's density: room for
  // about 4 x the ill-textured area keeps that density on the bundled example.
  assemble_options.atlas.reserve_factor = 4.0;
  const AssembledCreature assembled =
      assemble_creature(annotations, image.pixels, built, assemble_options);
  const double assemble_ms = ms_since(t);
  if (!assembled.ok()) {
    std::fprintf(stderr, "creatureshop build: stage assemble failed: %s\n",
                 assembled.error.c_str());
    return 1;
  }
  report.warnings.insert(report.warnings.end(), assembled.warnings.begin(),
                         assembled.warnings.end());
  for (const auto& f : assembled.part_fallbacks)
    for (ReportPart& rp : report.parts)
      if (rp.name == f.part) rp.fallbacks.push_back({"union", f.step, f.weakens_annotation});
  const double ill_fraction = ill_textured_area_fraction(assembled.textured);

  // Stage: inpaint.
  t = Clock::now();
  double inpainted_fraction = 0.0;
  const TexturedMesh creature =
      inpaint_creature(args, assembled, ill_fraction, report, inpainted_fraction);
  const double inpaint_ms = ms_since(t);
  report.texture = ReportTexture{creature.texture.cols, creature.texture.rows,
                                 assembled.atlas.density, inpainted_fraction, ill_fraction};

  // Stage: print: stood on its own ground, flat base, walls, plinth, printer colour.
  t = Clock::now();
  const PrintableToy printable = printable_toy(args, annotations, assembled.face_part, creature);
  if (!printable.ok()) {
    std::fprintf(stderr, "creatureshop build: stage print failed: %s\n", printable.error.c_str());
    return 1;
  }
  report_printable(printable, report);
  const double print_ms = ms_since(t);

  // Stage: export.
  t = Clock::now();
  if (const int status = write_models(args, creature, printable.toy, report); status != 0)
    return status;
  const double export_ms = ms_since(t);

  // Stage: preview.
  t = Clock::now();
  write_preview(args.out, creature, printable.toy, report);
  const double preview_ms = ms_since(t);

  report.timings_ms = {{"load", load_ms},
                       {"model", model_ms},
                       {"texture", assembled.texture_ms},
                       {"assemble", assemble_ms - assembled.texture_ms},
                       {"inpaint", inpaint_ms},
                       {"print", print_ms},
                       {"export", export_ms},
                       {"preview", preview_ms},
                       {"total", ms_since(t_total)}};
  if (const int status = write_report(args.out / "report.json", report); status != 0) return status;
  if (!args.quiet) {
    std::printf("creatureshop build: %zu part(s), %d vertices, %d faces, closed=%s -> %s\n",
                built.parts.size(), report.mesh.vertices, report.mesh.faces,
                report.mesh.closed ? "yes" : "no", args.out.c_str());
    for (const auto& w : report.warnings) std::printf("  warning: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace cs::cli
