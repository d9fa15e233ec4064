#include "pipeline/modeling/auto_orientation.h"

#include <cmath>
#include <limits>

namespace cs {

Eigen::Vector2d landmark_direction(
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Vector2d reference = Eigen::Vector2d::Zero();
  for (const auto& [a, b] : landmarks) {
    Eigen::Vector2d d = b - a;
    if (d.norm() == 0) continue;
    d.normalize();
    if (reference.norm() == 0) reference = d;
    sum += d.dot(reference) >= 0 ? d : Eigen::Vector2d(-d);  // pairs may be given either way round
  }
  return sum.norm() > 0 ? Eigen::Vector2d(sum.normalized()) : Eigen::Vector2d(1, 0);
}

AutoOrientationResult estimate_symmetry_orientation(
    PartModeler& modeler, const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks,
    const AutoOrientationOptions& options) {
  AutoOrientationResult result;
  if (landmarks.empty()) {
    result.error = "\"auto\" needs at least one landmark pair";
    return result;
  }
  const Eigen::Vector2d dir = landmark_direction(landmarks);
  const double inf = std::numeric_limits<double>::infinity();

  auto asymmetry = [&](double sign, double angle_deg) {
    ++result.evaluations;
    SymmetryOrientation o{sign * dir, angle_deg * M_PI / 180.0};
    const auto mesh = modeler.oriented_base(o);
    if (!mesh) return inf;
    const Plane plane = symmetry_plane(o, modeler.pivot());
    double sum = 0;
    for (const auto& [a, b] : landmarks) {
      const auto pa = front_surface_point(*mesh, a), pb = front_surface_point(*mesh, b);
      if (!pa || !pb) return inf;
      sum += (plane.reflect(*pa) - *pb).squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(landmarks.size()));
  };

  double best = inf, best_angle = 0, best_sign = 1;
  for (double sign : {1.0, -1.0}) {
    for (double a = sign > 0 ? 0.0 : options.coarse_step_deg; a <= options.max_angle_deg + 1e-9;
         a += options.coarse_step_deg) {
      const double s = asymmetry(sign, a);
      if (s < best) {
        best = s;
        best_angle = a;
        best_sign = sign;
      }
    }
  }
  if (best == inf) {
    result.error = "the landmarks do not lie on the part at any orientation";
    return result;
  }
  // Golden-section refinement inside the neighbouring coarse steps.
  double lo = std::max(0.0, best_angle - options.coarse_step_deg);
  double hi = std::min(options.max_angle_deg, best_angle + options.coarse_step_deg);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = asymmetry(best_sign, x1), f2 = asymmetry(best_sign, x2);
  for (int i = 0; i < options.refine_steps; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = asymmetry(best_sign, x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = asymmetry(best_sign, x2);
    }
  }
  const double refined = f1 < f2 ? x1 : x2;
  const double refined_value = std::min(f1, f2);
  if (refined_value < best) {
    best = refined_value;
    best_angle = refined;
  }
  result.orientation = SymmetryOrientation{best_sign * dir, best_angle * M_PI / 180.0};
  result.asymmetry_px = best;
  if (!modeler.set_orientation(result.orientation)) result.error = modeler.error();
  return result;
}

}  // namespace cs
