#include "pipeline/build_creature.h"

#include "pipeline/assembly/position_parts.h"
#include "pipeline/core/polygon.h"
#include "pipeline/mesh/mesh_checks.h"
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

CreatureBuild build_creature(const Annotations& ann, const BuildOptions& options) {
  CreatureBuild out;
  for (int i = 0; i < static_cast<int>(ann.parts.size()); ++i) {
    const PartAnnotation& part = ann.parts[static_cast<size_t>(i)];
    ModelPartOptions modeler_options = options.modeling;
    PartModeler modeler(modeler_options);
    PartResult r;
    r.name = part.name;
    r.mirrored_from = part.mirror_of;
    PartInput in = part_input(ann, i, out.parts);
    if (!modeler.build(in)) {
      out.failed_stage = "model";
      out.error = "part \"" + part.name + "\": " + modeler.error();
      return out;
    }
    if (part.symmetry.kind == SymmetryAnnotation::Kind::kAuto) {
      const AutoOrientationResult est =
          estimate_symmetry_orientation(modeler, in.landmarks, options.auto_orientation);
      if (!est.ok()) {
        out.failed_stage = "model";
        out.error = "part \"" + part.name + "\": symmetry \"auto\": " + est.error;
        return out;
      }
      r.orientation = est.orientation;
      r.orientation_estimated = true;
      r.auto_asymmetry_px = est.asymmetry_px;
    } else {
      r.orientation = in.orientation;
    }
    // A midline or landmark that contradicts the outline at this plane can fold the surface, and
    // so can a sharp corner matched too tightly. Drop the refinements one at a time, then match
    // the outline more loosely, rather than print a broken part; and say so.
    r.checks = check_mesh(modeler.model().mesh);
    for (int attempt = 0; attempt < 5 && r.checks.self_intersections > 0; ++attempt) {
      std::string change;
      if (!in.midline.empty()) {
        in.midline.clear();
        change = "midline ignored";
      } else if (!in.landmarks.empty()) {
        in.landmarks.clear();
        change = "landmark pairs ignored";
      } else {
        const double looser[] = {0.65, 0.5, 0.4};
        size_t step = 0;
        while (step < 3 && looser[step] >= modeler_options.sample_ratio) ++step;
        if (step == 3) break;
        modeler_options.sample_ratio = looser[step];
        modeler = PartModeler(modeler_options);
        change = "outline matched at " + std::to_string(static_cast<int>(100 * looser[step])) +
                 "% of the samples";
      }
      in.orientation = r.orientation;
      if (!modeler.build(in)) {
        out.failed_stage = "model";
        out.error = "part \"" + part.name + "\": " + modeler.error();
        return out;
      }
      out.warnings.push_back("part \"" + part.name + "\": " + change +
                             ": otherwise the surface folds onto itself at this symmetry plane; "
                             "check that the annotations match the drawing");
      r.checks = check_mesh(modeler.model().mesh);
    }
    const PartModel& m = modeler.model();
    r.mesh = m.mesh;
    r.plane = m.plane;
    r.mirror = modeler.topology().mirror;
    r.constraints = m.active_constraints;
    for (const auto& c : m.silhouette_constraints) r.silhouette_vertices.push_back(c.vertex);
    r.pivot = modeler.pivot();
    r.silhouette_constraints = static_cast<int>(m.silhouette_constraints.size());
    r.landmark_constraints = static_cast<int>(m.landmark_constraints.size());
    r.midline_constraints = static_cast<int>(m.midline_constraints.size());
    for (const auto& w : m.warnings) r.warnings.push_back("part \"" + part.name + "\": " + w);
    out.warnings.insert(out.warnings.end(), r.warnings.begin(), r.warnings.end());
    out.parts.push_back(std::move(r));
  }
  out.placements = position_parts(ann, out.parts, options.positioning);
  return out;
}

}  // namespace cs
