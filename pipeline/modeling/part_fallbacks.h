// The fallback ladder: a part that does not solve cleanly is repaired, never refused (contract
// cli.md, exit status).
//
// In: the part's modelling input (drawing frame, pixels) at the orientation already chosen, the
// modelling options, and the modeler after its first build (`built` false when that build
// failed). Out: the modeler holding the first valid solid, the input it was solved from, the
// steps that fired in order, and the solid's checks. Each step is applied on top of the ones
// before it, and only while the part is still not a valid solid (open, non-manifold,
// self-intersecting, or turned inside out) or its solve failed:
//   midline ignored; landmark pairs ignored; outline matched at 65, 50 and 40 % of the samples;
//   outline resampled and smoothed; plane turned toward the drawing to 3/4, 1/2 and 1/4 of its
//   angle, then into it; thickness halved; and last, plain inflation of the outline without the
//   symmetry terms (a height field and its mirror image: a valid solid whenever the outline
//   triangulates).
// `error` is set only when even the last resort fails, an internal bug.
#pragma once

#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/modeling/model_part.h"

#include <string>
#include <vector>

namespace cs {

struct PartFallback {
  std::string step;                // what changed, e.g. "midline ignored"
  bool weakens_annotation = true;  // an annotation (midline, landmark, outline, plane, k) gave way
};

struct PartFallbackOptions {
  std::vector<double> looser_sample_ratios = {0.65, 0.5, 0.4};
  int outline_smoothing_passes = 3;  // Laplacian passes (weight 1/2) over the resampled outline
  double outline_spacing_px = 3.0;   // even spacing of the resampled outline
  // The plane turned toward the drawing: these shares of the angle it started at, in turn.
  std::vector<double> angle_fractions = {0.75, 0.5, 0.25, 0.0};
  double min_angle_step_deg = 2.0;  // smaller turns are skipped
  double thickness_factor = 0.5;
};

struct SolvedPart {
  PartModeler modeler;
  PartInput input;  // what `modeler` was last built from
  MeshChecks checks;
  std::vector<PartFallback> fallbacks;
  std::string error;  // the last build's error, when no step gave a valid solid
  bool ok() const { return error.empty(); }
};

SolvedPart solve_part_with_fallbacks(PartModeler modeler, bool built, const PartInput& input,
                                     const ModelPartOptions& modeling,
                                     const PartFallbackOptions& options = {});

}  // namespace cs
