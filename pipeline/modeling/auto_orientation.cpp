#include "pipeline/modeling/auto_orientation.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <tuple>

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
    const auto mesh = modeler.oriented_base(o, options.stretch_to_outline);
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
  std::vector<std::tuple<double, double, double>> samples;  // sign, angle, asymmetry
  for (double sign : {1.0, -1.0}) {
    for (double a = sign > 0 ? 0.0 : options.coarse_step_deg; a <= options.max_angle_deg + 1e-9;
         a += options.coarse_step_deg) {
      const double s = asymmetry(sign, a);
      samples.emplace_back(sign, a, s);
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
  {
    // The criterion is evaluated on fitted surfaces whose outline matching changes in discrete
    // steps with the angle, so it is noisy at the pixel level: the estimate is the minimum of
    // the least-squares quadratic through the squared asymmetry of the coarse samples within
    // `fit_steps` steps of the best one (it is quadratic in the angle near its minimum).
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
    int used = 0;
    for (const auto& [sg, ang, val] : samples) {
      if (sg != best_sign ||
          std::abs(ang - best_angle) > options.fit_steps * options.coarse_step_deg + 1e-9 ||
          !std::isfinite(val))
        continue;
      const double x = (ang - best_angle) / options.coarse_step_deg;
      const Eigen::Vector3d row(1.0, x, x * x);
      AtA += row * row.transpose();
      Atb += row * (val * val);
      ++used;
    }
    if (used >= 4) {
      const Eigen::Vector3d c = AtA.ldlt().solve(Atb);
      if (c[2] > 0) {
        const double x = std::clamp(-c[1] / (2 * c[2]), -1.0, 1.0);
        best_angle =
            std::clamp(best_angle + x * options.coarse_step_deg, 0.0, options.max_angle_deg);
      }
    }
  }
  result.orientation = SymmetryOrientation{best_sign * dir, best_angle * M_PI / 180.0};
  result.asymmetry_px = best;
  if (!modeler.set_orientation(result.orientation)) result.error = modeler.error();
  return result;
}

}  // namespace cs
