#include "pipeline/build_creature.h"

#include "pipeline/assembly/position_parts.h"
#include "pipeline/core/polygon.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/modeling/part_fallbacks.h"
#include "pipeline/modeling/symmetry_plane.h"

#include <cmath>

namespace cs {

PartInput part_input(const Annotations& ann, int index, const std::vector<PartResult>& done) {
  const PartAnnotation& part = ann.parts[static_cast<size_t>(index)];
  const int H = ann.height;
  PartInput in;
  for (const auto& p : part.outline) in.outline.push_back(to_drawing_frame(p, H));
  for (const auto& lm : part.landmarks)
    in.landmarks.emplace_back(to_drawing_frame(lm.first, H), to_drawing_frame(lm.second, H));
  for (const auto& p : part.midline) in.midline.push_back(to_drawing_frame(p, H));
  in.thickness = part.thickness;
  if (part.symmetry.kind == SymmetryAnnotation::Kind::kExplicit) {
    in.orientation.direction = drawing_direction(part.symmetry.direction);
    in.orientation.angle_rad = part.symmetry.angle_deg * M_PI / 180.0;
    // A child part rotates about the centre of its junction with the parent (contract).
    if (part.parent >= 0) {
      const auto& parent = ann.parts[static_cast<size_t>(part.parent)];
      if (auto c = polygon::overlap_centroid(part.outline, parent.outline))
        in.pivot = Eigen::Vector3d(c->x(), H - c->y(), 0.0);
    }
  } else if (part.symmetry.kind == SymmetryAnnotation::Kind::kAbsent && part.parent >= 0 &&
             part.parent < static_cast<int>(done.size())) {
    in.orientation = done[static_cast<size_t>(part.parent)].orientation;  // central positioning
  }
  return in;
}

namespace {

// The "auto" orientation, or (when no angle makes the pair points symmetric) the plane the part
// would have without it, with a fallback that says so.
void estimate_orientation(PartModeler& modeler, bool& built, PartInput& in,
                          const BuildOptions& options, PartResult& r) {
  if (!built) return;
  const AutoOrientationResult est =
      estimate_symmetry_orientation(modeler, in.landmarks, options.auto_orientation);
  if (!est.ok()) {
    r.fallbacks.push_back({"symmetry \"auto\" failed (" + est.error + "); plane left at " +
                               std::to_string(std::lround(in.orientation.angle_rad * 180 / M_PI)) +
                               " degrees",
                           true});
    built = modeler.build(in);
    return;
  }
  in.orientation = est.orientation;
  r.orientation_estimated = true;
  r.auto_asymmetry_px = est.asymmetry_px;
}

// The result of one part from the modeler that solved it.
void take_model(const SolvedPart& solved, PartResult& r) {
  const PartModel& m = solved.modeler.model();
  r.orientation = solved.input.orientation;
  r.checks = solved.checks;
  r.mesh = m.mesh;
  r.plane = m.plane;
  r.mirror = solved.modeler.topology().mirror;
  r.constraints = m.active_constraints;
  for (const auto& c : m.silhouette_constraints) r.silhouette_vertices.push_back(c.vertex);
  r.pivot = solved.modeler.pivot();
  r.silhouette_constraints = static_cast<int>(m.silhouette_constraints.size());
  r.landmark_constraints = static_cast<int>(m.landmark_constraints.size());
  r.midline_constraints = static_cast<int>(m.midline_constraints.size());
  r.fallbacks.insert(r.fallbacks.end(), solved.fallbacks.begin(), solved.fallbacks.end());
  for (const auto& f : r.fallbacks)
    r.warnings.push_back("part \"" + r.name + "\": " + f.step +
                         ": otherwise the part is not a valid solid; check that the annotations "
                         "match the drawing");
  for (const auto& w : m.warnings) r.warnings.push_back("part \"" + r.name + "\": " + w);
}

}  // namespace

CreatureBuild build_creature(const Annotations& ann, const BuildOptions& options) {
  CreatureBuild out;
  for (int i = 0; i < static_cast<int>(ann.parts.size()); ++i) {
    const PartAnnotation& part = ann.parts[static_cast<size_t>(i)];
    PartResult r;
    r.name = part.name;
    r.mirrored_from = part.mirror_of;
    PartInput in = part_input(ann, i, out.parts);
    PartModeler modeler(options.modeling);
    bool built = modeler.build(in);
    if (part.symmetry.kind == SymmetryAnnotation::Kind::kAuto)
      estimate_orientation(modeler, built, in, options, r);
    // A part that folds, self-intersects or fails to solve is repaired, never refused.
    const SolvedPart solved =
        solve_part_with_fallbacks(std::move(modeler), built, in, options.modeling);
    if (!solved.ok()) {
      out.failed_stage = "model";
      out.error = "part \"" + part.name + "\": " + solved.error;
      return out;
    }
    take_model(solved, r);
    out.warnings.insert(out.warnings.end(), r.warnings.begin(), r.warnings.end());
    out.parts.push_back(std::move(r));
  }
  out.placements = position_parts(ann, out.parts, options.positioning);
  for (size_t i = 0; i < out.placements.size(); ++i)
    for (const std::string& step : out.placements[i].fallbacks)
      out.warnings.push_back("part \"" + out.parts[i].name + "\": " + step);
  return out;
}

}  // namespace cs
