#include "pipeline/modeling/part_fallbacks.h"

#include "pipeline/core/polygon.h"
#include "pipeline/modeling/triangulate_outline.h"

#include <cmath>
#include <functional>
#include <optional>

namespace cs {
namespace {

// One rung: changes the input or the options and says what it changed, or nullopt when it does
// not apply (nothing left to drop, or the setting is already that weak).
using Rung = std::function<std::optional<PartFallback>(PartInput&, ModelPartOptions&)>;

std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// Evenly resampled and Laplacian-smoothed, or nullopt when that would make it self-intersect or
// shrink it below the contract's smallest area.
std::optional<std::vector<Eigen::Vector2d>> smoothed_outline(
    const std::vector<Eigen::Vector2d>& outline, const PartFallbackOptions& o) {
  double perimeter = 0;
  for (size_t i = 0; i < outline.size(); ++i)
    perimeter += (outline[(i + 1) % outline.size()] - outline[i]).norm();
  const double spacing = std::min(o.outline_spacing_px, perimeter / 48.0);
  std::vector<Eigen::Vector2d> p = resample_closed_polygon(outline, spacing);
  if (p.size() < 8) return std::nullopt;
  for (int pass = 0; pass < o.outline_smoothing_passes; ++pass) {
    std::vector<Eigen::Vector2d> q(p.size());
    for (size_t i = 0; i < p.size(); ++i)
      q[i] = 0.5 * p[i] + 0.25 * (p[(i + p.size() - 1) % p.size()] + p[(i + 1) % p.size()]);
    p = std::move(q);
  }
  if (polygon::find_self_intersection(p) || std::abs(polygon::signed_area(p)) < 16.0)
    return std::nullopt;
  return p;
}

std::vector<Rung> ladder(const ModelPartOptions& modeling, const PartFallbackOptions& o,
                         double start_deg) {
  std::vector<Rung> rungs;
  rungs.push_back([](PartInput& in, ModelPartOptions&) -> std::optional<PartFallback> {
    if (in.midline.empty()) return std::nullopt;
    in.midline.clear();
    return PartFallback{"midline ignored", true};
  });
  rungs.push_back([](PartInput& in, ModelPartOptions&) -> std::optional<PartFallback> {
    if (in.landmarks.empty()) return std::nullopt;
    in.landmarks.clear();
    return PartFallback{"landmark pairs ignored", true};
  });
  for (const double ratio : o.looser_sample_ratios) {
    if (ratio >= modeling.sample_ratio) continue;
    rungs.push_back([ratio](PartInput&, ModelPartOptions& m) -> std::optional<PartFallback> {
      if (ratio >= m.sample_ratio) return std::nullopt;
      m.sample_ratio = ratio;
      return PartFallback{
          "outline matched at " + std::to_string(std::lround(100 * ratio)) + "% of the samples",
          true};
    });
  }
  rungs.push_back([o](PartInput& in, ModelPartOptions&) -> std::optional<PartFallback> {
    auto smooth = smoothed_outline(in.outline, o);
    if (!smooth) return std::nullopt;
    in.outline = std::move(*smooth);
    return PartFallback{"outline resampled and smoothed", false};
  });
  // The plane turned toward the drawing in steps: the largest angle that solves is kept.
  for (const double fraction : o.angle_fractions) {
    rungs.push_back(
        [o, fraction, start_deg](PartInput& in, ModelPartOptions&) -> std::optional<PartFallback> {
          const double from = in.orientation.angle_rad * 180.0 / M_PI;
          const double to = fraction * start_deg;
          if (std::abs(from) - std::abs(to) < o.min_angle_step_deg) return std::nullopt;
          in.orientation.angle_rad = (from < 0 ? -to : to) * M_PI / 180.0;
          return PartFallback{"plane turned from " + format_number(std::abs(from)) + " to " +
                                  format_number(to) + " degrees",
                              true};
        });
  }
  rungs.push_back([o](PartInput& in, ModelPartOptions&) -> std::optional<PartFallback> {
    const double k = in.thickness * o.thickness_factor;
    if (k < 0.05) return std::nullopt;
    const std::string what =
        "thickness lowered from " + format_number(in.thickness) + " to " + format_number(k);
    in.thickness = k;
    return PartFallback{what, true};
  });
  rungs.push_back([](PartInput& in, ModelPartOptions& m) -> std::optional<PartFallback> {
    m.inflation_only = true;
    m.inflation.relaxation_iterations = 0;
    in.orientation.angle_rad = 0.0;
    in.landmarks.clear();
    in.midline.clear();
    return PartFallback{"plain inflation of the outline, without the symmetry terms", true};
  });
  return rungs;
}

}  // namespace

SolvedPart solve_part_with_fallbacks(PartModeler modeler, bool built, const PartInput& input,
                                     const ModelPartOptions& modeling,
                                     const PartFallbackOptions& options) {
  SolvedPart out{std::move(modeler), input, {}, {}, {}};
  if (built) out.checks = check_mesh(out.modeler.model().mesh);
  if (built && is_valid_solid(out.checks)) return out;
  ModelPartOptions m = modeling;
  const double start_deg = std::abs(input.orientation.angle_rad) * 180.0 / M_PI;
  for (const Rung& rung : ladder(modeling, options, start_deg)) {
    std::optional<PartFallback> step = rung(out.input, m);
    if (!step) continue;
    out.fallbacks.push_back(std::move(*step));
    out.modeler = PartModeler(m);
    built = out.modeler.build(out.input);
    out.checks = built ? check_mesh(out.modeler.model().mesh) : MeshChecks{};
    if (built && is_valid_solid(out.checks)) return out;
  }
  out.error =
      built ? "even plain inflation of the outline is not a valid solid" : out.modeler.error();
  return out;
}

}  // namespace cs
