// cs-ground-truth-bench [--out DIR] [--models spot,quadruped,quadruped_b] [--quick]
//                       [--view YAW,PITCH]... [--paper-positioning]
//
// Geometry accuracy on independent ground truth (issue #12): every truth model (truth_model.h)
// drawn over a sweep of views (yaw 20-65, pitch 0-30), annotated by code (drawing.h), built
// in-process (build_creature, assemble_creature) with the given planes and with the paper's
// workflow (head "auto", the rest inheriting), and measured as the paper does: symmetric mean
// and max surface distance as a share of the truth's bounding-box diagonal, plane-normal error
// per part, silhouette IoU from two novel views. One table row per case; a case whose build
// weakened an annotation (report fallbacks) counts as a failure. With --out, each case's
// drawing, annotations, built creature and truth are written there, with views.png: the build
// over the truth from the drawing's view, both sides, behind and above.
#include "benchmarks/ground_truth/drawing.h"
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/io/obj_io.h"
#include "pipeline/mesh/surface_distance.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace cs;
using namespace cs::ground_truth;

namespace {

struct CaseResult {
  bool built = false;
  std::string error;
  double mean = 0, max = 0;                // share of the truth's diagonal
  double normal_max = 0, normal_mean = 0;  // rad
  double iou_side = 0, iou_top = 0;
  int weakened = 0;  // parts whose annotations gave way
  double seconds = 0;
};

TriMesh shifted_z(const TriMesh& m, double dz) {
  TriMesh out = m;
  out.V.col(2).array() += dz;
  return out;
}

TriMesh turned(const TriMesh& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& c) {
  TriMesh out = m;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    out.V.row(v) = (R * (Eigen::Vector3d(m.V.row(v)) - c) + c).transpose();
  return out;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

// The drawing, then the build (green) over the truth (red; both: yellow) from the drawing's
// view, its right, behind, its left and above, each turned about the truth's centre.
cv::Mat overlay_views(const cv::Mat3b& drawing_image, const TriMesh& built, const TriMesh& truth,
                      int w, int h) {
  const Eigen::Vector3d centre = truth.V.colwise().mean().transpose();
  std::vector<cv::Mat> panels{drawing_image};
  for (const auto& [yaw, pitch] :
       {std::pair{0.0, 0.0}, {90.0, 0.0}, {180.0, 0.0}, {270.0, 0.0}, {0.0, 90.0}}) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch * M_PI / 180, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    const cv::Mat1b a = silhouette(turned(built, R, centre), w, h);
    const cv::Mat1b b = silhouette(turned(truth, R, centre), w, h);
    cv::Mat3b panel(h, w, cv::Vec3b(255, 255, 255));
    panel.setTo(cv::Vec3b(60, 60, 220), b);
    panel.setTo(cv::Vec3b(60, 180, 60), a);
    panel.setTo(cv::Vec3b(80, 200, 200), a & b);
    panels.push_back(panel);
  }
  cv::Mat row;
  cv::hconcat(panels, row);
  cv::resize(row, row, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  return row;
}

// Depth of the truth against the build: the truth's root plane through the root's pivot (the
// outline centroid at Z = 0), then the 1D shift that minimises the mean distance nearby.
double align_depth(const TriMesh& built, const TriMesh& truth, const Plane& root_plane,
                   const Eigen::Vector2d& pivot, double diagonal) {
  double z0 = 0;
  if (root_plane.normal.z() > 0.2)
    z0 = -(root_plane.normal.x() * pivot.x() + root_plane.normal.y() * pivot.y() +
           root_plane.offset) /
         root_plane.normal.z();
  else
    z0 = truth.V.col(2).mean() - built.V.col(2).mean();
  SurfaceDistanceOptions quick;
  quick.samples_per_mesh = 3000;
  auto cost = [&](double dz) {
    return symmetric_surface_distance(built, shifted_z(truth, -dz), quick).mean;
  };
  double lo = z0 - 0.08 * diagonal, hi = z0 + 0.08 * diagonal;
  for (int i = 0; i < 18; ++i) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    (cost(m1) < cost(m2) ? hi : lo) = (cost(m1) < cost(m2) ? m2 : m1);
  }
  return 0.5 * (lo + hi);
}

CaseResult run_case(const TruthModel& model, const ModelView& view, Workflow workflow,
                    const BuildOptions& options, const fs::path& out_dir) {
  CaseResult r;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> truth_part;
  const Annotations drawn = annotate(model, view, workflow, truth_part);
  std::vector<TriMesh> meshes;
  for (const TruthPart& p : model.parts) meshes.push_back(view.apply(p.mesh));
  const cv::Mat3b picture = drawing(label_image(meshes, view.width, view.height));
  const std::string text = write_annotations(drawn);
  const AnnotationLoadResult loaded = parse_annotations(text);
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    cv::imwrite((out_dir / "drawing.png").string(), picture);
    std::ofstream(out_dir / "annotations.json") << text << "\n";
  }
  if (!loaded.ok()) {
    r.error = "annotations refused: " + loaded.problems.front().path + ": " +
              loaded.problems.front().message;
    return r;
  }
  const Annotations& ann = *loaded.annotations;
  const CreatureBuild built = build_creature(ann, options);
  if (!built.ok()) {
    r.error = built.failed_stage + ": " + built.error;
    return r;
  }
  const AssembledCreature assembled = assemble_creature(ann, picture, built);
  if (!assembled.ok()) {
    r.error = "assemble: " + assembled.error;
    return r;
  }
  r.built = true;
  std::vector<std::string> moved;  // parts the union moved off their outlines
  for (const auto& f : assembled.part_fallbacks)
    if (f.weakens_annotation) moved.push_back(f.part);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t i = 0; i < built.parts.size(); ++i) {
    bool weak = std::any_of(built.parts[i].fallbacks.begin(), built.parts[i].fallbacks.end(),
                            [](const PartFallback& f) { return f.weakens_annotation; });
    weak = weak || (i < built.placements.size() && !built.placements[i].fallbacks.empty()) ||
           std::find(moved.begin(), moved.end(), built.parts[i].name) != moved.end();
    r.weakened += weak ? 1 : 0;
  }
  const TriMesh& creature = assembled.textured.mesh;
  const TriMesh truth_raw = view.apply(model.whole);
  const double diagonal = bounding_box_diagonal(truth_raw);
  const Plane root_plane = view.apply(model.parts[static_cast<size_t>(truth_part[0])].plane);
  const Eigen::Vector2d pivot = built.parts[0].pivot.head<2>();
  const TriMesh truth =
      shifted_z(truth_raw, -align_depth(creature, truth_raw, root_plane, pivot, diagonal));
  const SurfaceDistance d = symmetric_surface_distance(creature, truth);
  r.mean = d.mean / diagonal;
  r.max = d.max / diagonal;
  for (size_t i = 0; i < built.parts.size(); ++i) {
    const Plane t = view.apply(model.parts[static_cast<size_t>(truth_part[i])].plane);
    const double e = std::acos(std::min(1.0, std::abs(t.normal.dot(built.parts[i].plane.normal))));
    r.normal_max = std::max(r.normal_max, e);
    r.normal_mean += e / static_cast<double>(built.parts.size());
  }
  const Eigen::Vector3d centre = truth.V.colwise().mean().transpose();
  const Eigen::Matrix3d side =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d top =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const int w = view.width, h = view.height;
  r.iou_side = iou(silhouette(turned(creature, side, centre), w, h),
                   silhouette(turned(truth, side, centre), w, h));
  r.iou_top = iou(silhouette(turned(creature, top, centre), w, h),
                  silhouette(turned(truth, top, centre), w, h));
  if (!out_dir.empty()) {
    std::ofstream(out_dir / "creature.obj") << obj_text({{"creature", creature}});
    std::ofstream(out_dir / "truth.obj") << obj_text({{"truth", truth}});
    cv::imwrite((out_dir / "views.png").string(), overlay_views(picture, creature, truth, w, h));
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out;
  std::string only;
  bool quick = false;
  BuildOptions options;
  std::vector<std::pair<double, double>> views;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    if (a == "--models" && i + 1 < argc) only = argv[++i];
    if (a == "--quick") quick = true;
    if (a == "--view" && i + 1 < argc) {  // YAW,PITCH: this view only (repeatable)
      double yaw = 0, pitch = 0;
      if (std::sscanf(argv[++i], "%lf,%lf", &yaw, &pitch) == 2) views.emplace_back(yaw, pitch);
    }
    if (a == "--paper-positioning") options.positioning.share_parent_plane = false;
  }
  std::vector<TruthModel> models;
  auto wanted = [&](const std::string& name) {
    return only.empty() || ("," + only + ",").find("," + name + ",") != std::string::npos;
  };
  if (wanted("spot")) {
    if (auto s = spot(fs::path(CS_SOURCE_DIR) / ".." / "shared" / "testdata" / "spot" / "spot.obj"))
      models.push_back(std::move(*s));
    else
      std::fprintf(
          stderr,
          "cs-ground-truth-bench: ../shared/testdata/spot/spot.obj not found: Spot skipped\n");
  }
  if (wanted("quadruped")) models.push_back(quadruped({}, false));
  if (wanted("quadruped_b")) {
    QuadrupedShape b;
    b.name = "quadruped_b";
    b.body_length = 1.2;
    b.body_height = 0.42;
    b.leg_length = 0.7;
    b.leg_radius = 0.06;
    b.knee_bend = 0.1;
    b.neck_length = 0.45;
    b.head_radius = 0.13;
    b.snout_length = 0.3;
    b.tail_curl_deg = 200;
    b.ear_length = 0.22;
    b.head_turn_deg = -3;
    models.push_back(quadruped(b, true));
  }
  if (views.empty())
    for (const double yaw : quick ? std::vector<double>{35} : std::vector<double>{20, 35, 50, 65})
      for (const double pitch : quick ? std::vector<double>{15} : std::vector<double>{0, 15, 30})
        views.emplace_back(yaw, pitch);
  std::printf(
      "| model | yaw | pitch | workflow | mean %% | max %% | normal max / mean rad | IoU side / "
      "top | weakened parts | s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const TruthModel& model : models) {
    for (const Workflow wf : {Workflow::kGivenPlanes, Workflow::kInherit}) {
      std::vector<double> means, maxes, normals;
      int failures = 0, cases = 0;
      for (const auto& [yaw, pitch] : views) {
        ViewSpec spec;
        spec.yaw_deg = yaw;
        spec.pitch_deg = pitch;
        const ModelView view = fit_view(model, spec);
        std::ostringstream name;
        name << model.name << "_y" << yaw << "_p" << pitch
             << (wf == Workflow::kInherit ? "_inherit" : "_given");
        const CaseResult r =
            run_case(model, view, wf, options, out.empty() ? fs::path() : out / name.str());
        ++cases;
        const std::string label = model.name + (model.held_out ? " (held out)" : "");
        if (!r.built) {
          ++failures;
          std::printf("| %s | %.0f | %.0f | %s | FAIL: %s |||||| \n", label.c_str(), yaw, pitch,
                      to_string(wf), r.error.c_str());
          continue;
        }
        if (r.weakened > 0) ++failures;
        means.push_back(100 * r.mean);
        maxes.push_back(100 * r.max);
        normals.push_back(r.normal_max);
        std::printf(
            "| %s | %.0f | %.0f | %s | %.2f | %.2f | %.3f / %.3f | %.3f / %.3f | %d | %.1f |\n",
            label.c_str(), yaw, pitch, to_string(wf), 100 * r.mean, 100 * r.max, r.normal_max,
            r.normal_mean, r.iou_side, r.iou_top, r.weakened, r.seconds);
        std::fflush(stdout);
      }
      std::printf(
          "| **%s, %s: median** | | | | %.2f | %.2f | %.3f | | %d of %d cases failed or weakened | "
          "|\n",
          model.name.c_str(), to_string(wf), median(means), median(maxes), median(normals),
          failures, cases);
    }
  }
  return 0;
}
