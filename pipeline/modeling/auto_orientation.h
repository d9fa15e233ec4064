// Annotation "auto" (contract annotations.md; paper 4.2.3): the symmetry-plane orientation of a
// part estimated from its symmetric landmark pairs.
//
// In: a PartModeler built on the part's outline, and at least one landmark pair (drawing frame).
// Out: the direction of P(n), taken from the pairs, and the angle (and sign of the direction) at
// which the pair points, lifted onto the surface modelled at that angle (the base stretched to
// span the outline, turned into the plane and fitted to the outline), are most nearly mirror
// images about the plane; the residual asymmetry in pixels. The modeler is left at the chosen
// orientation.
#pragma once

#include "pipeline/modeling/model_part.h"

#include <string>
#include <utility>
#include <vector>

namespace cs {

struct AutoOrientationOptions {
  double max_angle_deg = 85.0;
  double coarse_step_deg = 5.0;
  // The angle is refined by a quadratic fitted to the coarse samples within this many steps of
  // the best one (no further evaluations).
  int fit_steps = 2;
  // Lift the landmarks onto the base stretched to span the outline at each candidate angle
  // (PartModeler::oriented_base); without it the far landmark comes out too shallow.
  bool stretch_to_outline = true;
};

struct AutoOrientationResult {
  SymmetryOrientation orientation;
  double asymmetry_px = 0.0;  // RMS distance between a lifted point and its partner's mirror image
  int evaluations = 0;
  std::string error;
  bool ok() const { return error.empty(); }
};

AutoOrientationResult estimate_symmetry_orientation(
    PartModeler& modeler, const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks,
    const AutoOrientationOptions& options = {});

// The direction of P(n) from landmark pairs: the mean pair direction (drawing frame, unit).
Eigen::Vector2d landmark_direction(
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks);

}  // namespace cs
