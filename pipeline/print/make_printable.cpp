#include "pipeline/print/make_printable.h"

#include "pipeline/export/print_transform.h"
#include "pipeline/print/flat_base.h"
#include "pipeline/print/plinth.h"
#include "pipeline/print/soft_proof.h"
#include "pipeline/print/stability.h"

#include <Eigen/Geometry>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

namespace cs {
namespace {

constexpr int kPatchRows = 8;  // the strip of solid colours appended below the atlas
constexpr int kCapPatch = 0, kPlinthTopPatch = 1, kPlinthSidePatch = 2, kPatches = 3;

// Appends a strip of kPatches solid colours below the atlas and a uv row at each patch's
// centre; existing uvs are rescaled so that they keep their texels. Returns the first new row.
int append_colour_patches(TexturedMesh& m) {
  const int h = m.texture.rows, w = m.texture.cols;
  cv::Mat grown(h + kPatchRows, w, CV_8UC3, cv::Scalar(255, 255, 255));
  m.texture.copyTo(grown(cv::Rect(0, 0, w, h)));
  m.texture = grown;
  m.uv.col(1) = (m.uv.col(1).array() * h + kPatchRows) / (h + kPatchRows);
  const Eigen::Index first = m.uv.rows();
  m.uv.conservativeResize(first + kPatches, 2);
  for (int k = 0; k < kPatches; ++k)
    m.uv.row(first + k) << (k + 0.5) / kPatches, 0.5 * kPatchRows / (h + kPatchRows);
  return static_cast<int>(first);
}

void paint_patch(TexturedMesh& m, int patch, const cv::Vec3b& bgr) {
  const int w = m.texture.cols, h = m.texture.rows;
  const int x0 = patch * w / kPatches, x1 = (patch + 1) * w / kPatches;
  m.texture(cv::Rect(x0, h - kPatchRows, x1 - x0, kPatchRows))
      .setTo(cv::Scalar(bgr[0], bgr[1], bgr[2]));
}

// Mean texture colour at the given uv rows (the cut's rim).
cv::Vec3b mean_colour_at(const TexturedMesh& m, const std::vector<int>& uv_rows) {
  cv::Vec3d sum(0, 0, 0);
  for (int t : uv_rows) {
    const int x = std::clamp(static_cast<int>(m.uv(t, 0) * m.texture.cols), 0, m.texture.cols - 1);
    const int y =
        std::clamp(static_cast<int>((1.0 - m.uv(t, 1)) * m.texture.rows), 0, m.texture.rows - 1);
    const cv::Vec3b c = m.texture.at<cv::Vec3b>(y, x);
    sum += cv::Vec3d(c[0], c[1], c[2]);
  }
  if (uv_rows.empty()) return {200, 200, 200};
  sum /= static_cast<double>(uv_rows.size());
  return {cv::saturate_cast<uchar>(sum[0]), cv::saturate_cast<uchar>(sum[1]),
          cv::saturate_cast<uchar>(sum[2])};
}

struct BasePlan {
  double cut_mm = 0;
  bool plinth = false;
};

// #V thickness each vertex needs: the wall minimum, twice that within that distance of a seam
// between a part and another (a neck, a leg's top), so that no limb snaps off.
Eigen::VectorXd required_walls(const TriMesh& m, const std::vector<int>& face_part, double wall) {
  const Eigen::Index n = m.V.rows();
  std::vector<int> part_of(static_cast<size_t>(n), -3);
  std::vector<char> seam(static_cast<size_t>(n), 0);
  for (Eigen::Index f = 0; f < m.F.rows() && static_cast<size_t>(f) < face_part.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& p = part_of[static_cast<size_t>(m.F(f, k))];
      const int q = face_part[static_cast<size_t>(f)];
      if (p == -3)
        p = q;
      else if (p != q)
        seam[static_cast<size_t>(m.F(f, k))] = 1;
    }
  std::vector<Eigen::Vector3d> seam_points;
  for (Eigen::Index v = 0; v < n; ++v)
    if (seam[static_cast<size_t>(v)]) seam_points.push_back(m.V.row(v));
  Eigen::VectorXd required = Eigen::VectorXd::Constant(n, wall);
  const double reach2 = 4.0 * wall * wall;
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d p = m.V.row(v);
    for (const auto& s : seam_points)
      if ((p - s).squaredNorm() < reach2) {
        required(v) = 2 * wall;
        break;
      }
  }
  return required;
}

// Area (mm^2) of the faces measured thinner than `wall` (faces without a measure left out).
double thin_area(const TriMesh& m, const Eigen::VectorXd& thickness, double wall) {
  const Eigen::VectorXd area = face_areas(m.V, m.F);
  double thin = 0;
  for (Eigen::Index f = 0; f < m.F.rows() && f < thickness.size(); ++f)
    if (thickness(f) >= 0 && thickness(f) < wall) thin += area(f);
  return thin;
}

// Moves the toy so that z_from lands on z_to, and scales it about the plate by s.
void place(TexturedMesh& toy, double z_from, double z_to, double s, const Eigen::Vector2d& plate) {
  toy.mesh.V.col(2).array() += z_to - z_from;
  const Eigen::RowVector3d lo = toy.mesh.V.colwise().minCoeff(),
                           hi = toy.mesh.V.colwise().maxCoeff();
  const Eigen::RowVector3d mid(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0);
  toy.mesh.V =
      ((toy.mesh.V.rowwise() - mid) * s).rowwise() + Eigen::RowVector3d(plate.x(), plate.y(), 0.0);
}

std::vector<std::string> small_parts(const TexturedMesh& toy, const std::vector<int>& face_part,
                                     const std::vector<PrintablePart>& parts,
                                     const Eigen::VectorXd& thickness,
                                     const Eigen::VectorXd& required, double wall, double risk_mm) {
  std::vector<std::string> out;
  for (size_t p = 0; p < parts.size(); ++p) {
    if (parts[p].parent < 0) continue;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    double thinnest = 1e300;
    for (Eigen::Index f = 0; f < toy.mesh.F.rows() && static_cast<size_t>(f) < face_part.size();
         ++f) {
      if (face_part[static_cast<size_t>(f)] != static_cast<int>(p)) continue;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d v = toy.mesh.V.row(toy.mesh.F(f, k));
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const bool at_joint = required(toy.mesh.F(f, 0)) > wall ||
                            required(toy.mesh.F(f, 1)) > wall || required(toy.mesh.F(f, 2)) > wall;
      if (at_joint && f < thickness.size() && thickness(f) > 0)
        thinnest = std::min(thinnest, std::max(thickness(f), required(toy.mesh.F(f, 0))));
    }
    if (hi.x() < lo.x()) continue;
    if (fits_small_parts_cylinder(hi - lo) && thinnest < risk_mm) out.push_back(parts[p].name);
  }
  return out;
}

}  // namespace

bool fits_small_parts_cylinder(const Eigen::Vector3d& extents_mm) {
  std::array<double, 3> e{extents_mm.x(), extents_mm.y(), extents_mm.z()};
  std::sort(e.begin(), e.end());
  return std::hypot(e[0], e[1]) <= 31.7 && e[2] <= 57.1;
}

namespace {

struct Attempt {
  const TexturedMesh& creature;
  const std::vector<int>& face_part;
  const std::vector<PrintablePart>& parts;
  const MakePrintableOptions& options;
  const PrinterRules rules;
  Eigen::Vector3d up;
};

// Scale and stand the creature, then thicken its walls (at the final size: walls are in mm).
std::string stand_and_thicken(const Attempt& a, double creature_height, TexturedMesh& toy,
                              PrintableToy& out) {
  PrintTransformOptions t;
  t.print_height_mm = creature_height;
  t.plate_centre_mm = a.options.plate_centre_mm;
  t.up = a.up;
  const PrintTransform transform = print_transform(a.creature.mesh.V, t);
  if (!transform.ok()) return transform.error;
  toy = a.creature;
  toy.mesh.V = transform.apply(a.creature.mesh.V);
  const double wall = a.rules.min_wall_mm * a.options.wall_margin;
  const Eigen::VectorXd required = required_walls(toy.mesh, a.face_part, wall);
  const ThickenResult thick = thicken_thin_walls(toy.mesh, required, a.options.walls);
  if (!thick.error.empty()) {  // a valid creature still prints: unthickened, and said so
    out.warnings.push_back("print: walls not checked or thickened: " + thick.error);
    return {};
  }
  out.report.min_wall_before_mm = thick.min_before_mm;
  out.report.min_wall_after_mm = thick.min_after_mm;
  out.report.thickened_area_share = thick.thickened_area_share;
  out.report.thin_area_mm2 =
      thin_area(thick.mesh, thick.face_thickness_after_mm, a.rules.min_wall_mm);
  out.warnings.insert(out.warnings.end(), thick.warnings.begin(), thick.warnings.end());
  toy.mesh = thick.mesh;
  // A joint's thickness after: what was measured there, or what it was made to reach.
  out.report.small_parts = small_parts(toy, a.face_part, a.parts, thick.face_thickness_before_mm,
                                       required, wall, std::max(5.0, 3.0 * a.rules.min_wall_mm));
  return {};
}

// The plinth is a wall too: at least the printer's minimum, with the same margin.
double plinth_thickness(const Attempt& a) {
  return std::max(a.options.plinth_thickness_mm, 1.5 * a.rules.min_wall_mm * a.options.wall_margin);
}

// One way of standing the toy, and what decides between the ways.
struct Stand {
  PrintableToy toy;        // with its base; the report's base fields filled
  size_t feet = 0;         // contacts of at least a 1 mm-radius disc's area
  cv::Vec3b rim{0, 0, 0};  // the cut rim's mean colour, for the base's solid colours
};

// Cut `toy` (patches already appended) flat, close the base (a cap, or the plinth), and
// measure how it stands.
std::string base_and_stand(const Attempt& a, const BasePlan& plan, const TexturedMesh& toy,
                           int patches, Stand& s) {
  const double level = toy.mesh.V.col(2).minCoeff() + plan.cut_mm;
  FlatBase base = cut_flat_base(toy, a.face_part, level, {plan.plinth ? -1 : patches + kCapPatch});
  if (!base.ok()) return base.error;
  s.rim = mean_colour_at(base.toy, base.rim_uv);
  const double t = plan.plinth ? plinth_thickness(a) : 0.0;
  place(base.toy, base.level, t, 1.0, a.options.plate_centre_mm);
  ReportPrint& r = s.toy.report;
  if (plan.plinth) {
    PlinthOptions po;
    po.thickness_mm = t;
    po.min_tipping_deg = a.options.min_tipping_deg + 0.5;
    po.top_uv = patches + kPlinthTopPatch;
    po.side_uv = patches + kPlinthSidePatch;
    const Plinth plinth = size_plinth(base, po);
    if (std::string err = join_plinth(base, plinth, po); !err.empty()) return err;
    r.contact_area_mm2 = plinth.area_mm2;
  } else {
    r.contact_area_mm2 = base.contact_area;
  }
  // A smaller contact is a foot's tip barely clipped, the rest of that foot hovering over the
  // plate.
  s.feet = static_cast<size_t>(std::count_if(base.loop_areas.begin(), base.loop_areas.end(),
                                             [](double area) { return area >= M_PI; }));
  r.tipping_angle_deg = plate_tipping_angle_deg(base.toy.mesh, 1e-6);
  r.rest_tilt_deg = 0.0;  // the flat base lies on the plate
  r.cut_mm = plan.cut_mm;
  r.plinth = plan.plinth;
  s.toy.toy = std::move(base.toy);
  s.toy.face_part = std::move(base.face_part);
  return {};
}

// The base's solid colours: the cap and the plinth's side in the rim's colour, the plinth's
// top a pale tint of it.
void paint_base(TexturedMesh& toy, const cv::Vec3b& rim) {
  paint_patch(toy, kCapPatch, rim);
  paint_patch(toy, kPlinthSidePatch, rim);
  paint_patch(toy, kPlinthTopPatch, 0.35 * rim + 0.65 * cv::Vec3b(245, 245, 245));
}

// The last resort when no base can be made (cross-sections that touch themselves): the toy as
// stood and thickened, on its lowest point, and the report and warnings say so.
void stand_without_base(const Attempt& a, TexturedMesh toy, const std::string& why,
                        PrintableToy& out) {
  out.warnings.push_back("print: no flat base or plinth (" + why +
                         "); the toy is printed on its lowest point");
  place(toy, toy.mesh.V.col(2).minCoeff(), 0.0, 1.0, a.options.plate_centre_mm);
  out.report.tipping_angle_deg = plate_tipping_angle_deg(toy.mesh, 0.05);
  out.report.cut_mm = 0;
  out.report.contact_area_mm2 = 0;
  out.report.plinth = false;
  out.face_part = a.face_part.size() == static_cast<size_t>(toy.mesh.F.rows())
                      ? a.face_part
                      : std::vector<int>(static_cast<size_t>(toy.mesh.F.rows()), -1);
  out.toy = std::move(toy);
}

// Final uniform scale to the exact height (>= 1 by construction: walls only grow).
void scale_to_height(PrintableToy& out, const MakePrintableOptions& o) {
  const double top = out.toy.mesh.V.col(2).maxCoeff();
  const double s = o.print_height_mm / top;
  place(out.toy, 0.0, 0.0, s, o.plate_centre_mm);
  out.report.contact_area_mm2 *= s * s;
  out.report.cut_mm *= s;
  out.report.height_mm = out.toy.mesh.V.col(2).maxCoeff();
}

void proof_colours(PrintableToy& out, const Attempt& a) {
  if (!a.rules.full_colour) return;
  SoftProofOptions proof;
  proof.icc_profile =
      a.options.icc_profile.empty() ? default_cmyk_profile() : a.options.icc_profile;
  proof.colour_boost = a.options.colour_boost.value_or(a.rules.colour_boost);
  if (proof.icc_profile.empty()) {
    out.warnings.push_back("print colour: no CMYK profile installed; the texture is sent as drawn");
    return;
  }
  SoftProofResult proofed = soft_proof_texture(out.toy.texture, proof);
  if (!proofed.error.empty()) {
    out.warnings.push_back("print colour: " + proofed.error + "; the texture is sent as drawn");
    return;
  }
  out.toy.texture = proofed.texture;
  out.report.colour_profile = proofed.profile_name;
  out.report.mean_dE_to_gamut = proofed.mean_dE_to_gamut;
}

}  // namespace

PrintableToy make_printable(const TexturedMesh& creature, const std::vector<int>& face_part,
                            const std::vector<PrintablePart>& parts,
                            const MakePrintableOptions& options) {
  PrintableToy out;
  if (creature.mesh.F.rows() == 0 || creature.texture.empty() || creature.uv.rows() == 0) {
    out.error = "make printable: the creature has no faces or no texture";
    return out;
  }
  const CreatureGround ground = find_creature_ground(creature.mesh, options.ground);
  const Attempt a{creature, face_part, parts, options, printer_rules(options.printer), ground.up};
  out.report.printer = to_string(options.printer);
  out.report.up = {ground.up.x(), ground.up.y(), ground.up.z()};
  TexturedMesh toy;
  if (std::string err = stand_and_thicken(a, options.print_height_mm, toy, out); !err.empty()) {
    out.error = "make printable: " + err;
    return out;
  }
  // Every trial shares the one grown atlas; its solid colours are painted for the chosen one.
  const int patches = append_colour_patches(toy);
  // The final rescale to the height grows the cut by H / (H - cut): cut so that it ends within
  // the allowed depth.
  const double allowed = options.max_cut_mm_at_80 * options.print_height_mm / 80.0;
  const double max_cut = allowed * options.print_height_mm / (options.print_height_mm + allowed);
  // Of the cuts that stand it, the shallowest that sets the most feet on the plate: a foot
  // left hovering a fraction of a millimetre above it would print on support.
  std::optional<Stand> best;
  for (int step = 1; step <= 6; ++step) {
    Stand trial{out};
    const std::string err = base_and_stand(a, {max_cut * step / 6.0, false}, toy, patches, trial);
    if (err.empty() && trial.toy.report.tipping_angle_deg >= options.min_tipping_deg &&
        (!best || trial.feet > best->feet))
      best = std::move(trial);
  }
  if (!best) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "print: does not reach %.0f degrees before tipping on its own feet; standing it "
                  "on a plinth",
                  options.min_tipping_deg);
    out.warnings.push_back(why);
    Stand on_plinth{out};
    if (std::string err = base_and_stand(a, {max_cut / 3.0, true}, toy, patches, on_plinth);
        err.empty())
      best = std::move(on_plinth);
    else
      stand_without_base(a, std::move(toy), err, out);
  }
  if (best) {
    out = std::move(best->toy);
    paint_base(out.toy, best->rim);
  }
  scale_to_height(out, options);
  proof_colours(out, a);
  return out;
}

}  // namespace cs
