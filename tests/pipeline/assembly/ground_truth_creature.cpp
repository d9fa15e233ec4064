#include "tests/pipeline/assembly/ground_truth_creature.h"

#include "pipeline/assembly/union_parts.h"
#include "pipeline/core/polygon.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace cs::testing {
namespace {

// One part in the creature's own frame (x forward, y up, z left-right), pixels.
struct PosedPart {
  const char* name;
  Eigen::Vector3d centre;
  Eigen::Vector3d long_axis;
  double long_semi_axis, short_semi_axis;
  int parent;         // index, -1 for the root
  int twin;           // index of the near twin for a far twin, else -1
  cv::Scalar colour;  // BGR
};

const std::vector<PosedPart>& creature_parts() {
  static const std::vector<PosedPart> parts = {
      {"body", {0, 0, 0}, {1, 0, 0}, 190, 105, -1, -1, {60, 150, 240}},
      {"head", {215, 95, 0}, {1, 0.35, 0}, 85, 70, 0, -1, {80, 200, 250}},
      {"leg_front_near", {110, -120, 50}, {0, 1, 0}, 85, 34, 0, -1, {200, 120, 60}},
      {"leg_front_far", {110, -120, -50}, {0, 1, 0}, 85, 34, 0, 2, {150, 90, 40}},
      {"leg_back_near", {-110, -120, 50}, {0, 1, 0}, 85, 34, 0, -1, {90, 180, 90}},
      {"leg_back_far", {-110, -120, -50}, {0, 1, 0}, 85, 34, 0, 4, {60, 130, 60}},
      {"tail", {-235, 50, 0}, {-1, 0.8, 0}, 75, 22, 0, -1, {160, 60, 180}},
      {"ear_near", {205, 170, 30}, {-0.3, 1, 0}, 42, 16, 1, -1, {120, 120, 230}},
      {"ear_far", {205, 170, -30}, {-0.3, 1, 0}, 42, 16, 1, 7, {90, 90, 180}},
  };
  return parts;
}

Eigen::Matrix3d spheroid_frame(const Spheroid& s) {
  Eigen::Matrix3d M;
  M << s.long_semi_axis * s.long_axis, s.short_semi_axis * s.side_axis(),
      s.short_semi_axis * s.normal;
  return M;
}

// Depths Z where the line through (x, y) along Z crosses the spheroid, nearest the viewer first.
std::vector<double> crossings_along_z(const Spheroid& s, const Eigen::Vector2d& xy) {
  const Eigen::Matrix3d Minv = spheroid_frame(s).inverse();
  const Eigen::Vector3d q0 = Minv * (Eigen::Vector3d(xy.x(), xy.y(), 0) - s.center);
  const Eigen::Vector3d w = Minv * Eigen::Vector3d::UnitZ();
  const double a = w.squaredNorm(), b = q0.dot(w), c = q0.squaredNorm() - 1;
  const double disc = b * b - a * c;
  if (disc <= 0) return {};
  return {(-b + std::sqrt(disc)) / a, (-b - std::sqrt(disc)) / a};
}

// Moves the spheroid along Z so that its symmetry plane passes through `anchor`.
void put_plane_through(Spheroid& s, const Eigen::Vector3d& anchor) {
  const Eigen::Vector3d& n = s.normal;
  s.center.z() =
      anchor.z() -
      (n.x() * (s.center.x() - anchor.x()) + n.y() * (s.center.y() - anchor.y())) / n.z();
}

std::vector<Point2> image_outline(const Spheroid& s, int height) {
  std::vector<Point2> out;
  for (const auto& p : spheroid_outline(s, 160)) out.emplace_back(p.x(), height - p.y());
  return out;
}

}  // namespace

GroundTruthCreature ground_truth_creature(const CreatureOptions& options) {
  GroundTruthCreature out;
  const int W = options.width, H = options.height;
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(options.pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(options.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Vector3d origin(0.5 * W, 0.5 * H, 0);
  Eigen::Vector3d normal = R * Eigen::Vector3d::UnitZ();  // the creature's left-right axis
  if (normal.z() < 0) normal = -normal;

  std::vector<PosedPart> posed = creature_parts();
  if (!options.ears)
    posed.erase(
        std::remove_if(posed.begin(), posed.end(),
                       [](const PosedPart& p) { return std::string(p.name).find("ear") == 0; }),
        posed.end());
  std::vector<std::vector<Point2>> outlines;
  for (size_t i = 0; i < posed.size(); ++i) {
    const PosedPart& p = posed[i];
    TruthPart t;
    t.name = p.name;
    t.shape.center = origin + R * p.centre;
    t.shape.long_semi_axis = p.long_semi_axis;
    t.shape.short_semi_axis = p.short_semi_axis;
    t.shape.long_axis = (R * p.long_axis).normalized();
    // Every part's plane is parallel to the body's (all long axes lie in the creature's x-y plane).
    t.shape.normal = normal;
    outlines.push_back(image_outline(t.shape, H));
    for (const auto& q : outlines.back())
      if (q.x() < 1 || q.y() < 1 || q.x() > W - 1 || q.y() > H - 1) {
        out.error = std::string("outline of ") + p.name + " leaves the image";
        return out;
      }

    if (p.parent >= 0) {
      const TruthPart& parent = out.parts[static_cast<size_t>(p.parent)];
      const auto centre =
          polygon::overlap_centroid(outlines.back(), outlines[static_cast<size_t>(p.parent)]);
      if (!centre) {
        out.error = std::string(p.name) + " does not overlap its parent";
        return out;
      }
      const Eigen::Vector2d xy(centre->x(), H - centre->y());
      const std::vector<double> depths = crossings_along_z(parent.shape, xy);
      if (depths.empty()) {
        out.error =
            std::string("the line through the junction of ") + p.name + " misses its parent";
        return out;
      }
      const bool near_twin = std::any_of(posed.begin(), posed.end(), [&](const PosedPart& o) {
        return o.twin == static_cast<int>(i);
      });
      const bool far_twin = p.twin >= 0;
      auto side = [&](const Eigen::Vector3d& x) {
        return parent.shape.normal.dot(x - parent.shape.center);
      };
      std::optional<Eigen::Vector3d> anchor;
      if (near_twin) {
        anchor = Eigen::Vector3d(xy.x(), xy.y(), depths.front());
        t.rule = PartPlacement::Rule::kBiasedNear;
      } else if (far_twin) {
        // The near twin's anchor is on its plane: recover it from the near twin's placement.
        const TruthPart& near = out.parts[static_cast<size_t>(p.twin)];
        const double near_side = side(near.shape.center);
        for (double d : depths)
          if (side({xy.x(), xy.y(), d}) * near_side < 0) {
            anchor = Eigen::Vector3d(xy.x(), xy.y(), d);
            break;
          }
        if (!anchor) anchor = Eigen::Vector3d(xy.x(), xy.y(), depths.back());
        t.rule = PartPlacement::Rule::kBiasedFar;
      } else if (std::abs(t.shape.normal.dot(parent.shape.normal)) > std::cos(0.5 * M_PI / 180)) {
        // One plane of symmetry: a part on the parent's plane (a head on the body's) shares it.
        const Eigen::Vector3d n = parent.shape.normal;
        const double z = parent.shape.center.z() - (n.x() * (xy.x() - parent.shape.center.x()) +
                                                    n.y() * (xy.y() - parent.shape.center.y())) /
                                                       n.z();
        anchor = Eigen::Vector3d(xy.x(), xy.y(), z);
        t.rule = PartPlacement::Rule::kCoplanar;
      } else {
        // The plane through the junction centre at Z = 0, where the part is modelled; it stays if
        // it meets the parent there.
        put_plane_through(t.shape, {xy.x(), xy.y(), 0});
        if (solids_intersect(spheroid_mesh(t.shape, 32, 64), parent.mesh)) {
          t.rule = PartPlacement::Rule::kIntersecting;
        } else {
          anchor = Eigen::Vector3d(xy.x(), xy.y(), 0.5 * (depths[0] + depths[1]));
          t.rule = PartPlacement::Rule::kCentral;
        }
      }
      if (anchor) put_plane_through(t.shape, *anchor);
    }
    t.mesh = spheroid_mesh(t.shape, options.truth_rings, options.truth_segments);
    if ((t.rule == PartPlacement::Rule::kBiasedNear || t.rule == PartPlacement::Rule::kBiasedFar) &&
        !solids_intersect(t.mesh, out.parts[static_cast<size_t>(p.parent)].mesh)) {
      out.error = std::string(p.name) + " only touches its parent at the biased anchor";
      return out;
    }
    out.parts.push_back(std::move(t));
  }

  // The annotations, as a careful user draws them: every part's full outline, its plane, the
  // head's eyes, parents, and mirror_of for the far legs.
  Annotations ann;
  ann.width = W;
  ann.height = H;
  for (size_t i = 0; i < posed.size(); ++i) {
    const TruthPart& t = out.parts[i];
    PartAnnotation a;
    a.name = t.name;
    a.outline = outlines[i];
    a.symmetry.kind = SymmetryAnnotation::Kind::kExplicit;
    a.symmetry.direction = Point2(t.shape.normal.x(), -t.shape.normal.y());
    a.symmetry.angle_deg = std::acos(std::clamp(t.shape.normal.z(), -1.0, 1.0)) * 180 / M_PI;
    if (t.name == "head")
      for (const auto& [l, r] : spheroid_landmarks(t.shape, 1))
        a.landmarks.push_back({Point2(l.x(), H - l.y()), Point2(r.x(), H - r.y())});
    if (posed[i].parent >= 0) a.attach_to = posed[static_cast<size_t>(posed[i].parent)].name;
    if (posed[i].twin >= 0) a.mirror_of = posed[static_cast<size_t>(posed[i].twin)].name;
    ann.parts.push_back(std::move(a));
  }
  const AnnotationLoadResult parsed =
      parse_annotations(write_annotations(ann), {Eigen::Vector2i(W, H)});
  if (!parsed.ok()) {
    out.error =
        "generated annotations rejected: " +
        (parsed.problems.empty() ? std::string("?") : format_problem("", parsed.problems[0]));
    return out;
  }
  out.annotations = *parsed.annotations;

  // The drawing: flat colours with dark outlines, the farthest part (lowest centre Z) first.
  out.drawing = cv::Mat(H, W, CV_8UC3, cv::Scalar(245, 245, 245));
  std::vector<size_t> order(posed.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return out.parts[a].shape.center.z() < out.parts[b].shape.center.z();
  });
  for (size_t i : order) {
    std::vector<cv::Point> poly;
    for (const auto& q : outlines[i])
      poly.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    cv::fillPoly(out.drawing, std::vector<std::vector<cv::Point>>{poly}, posed[i].colour,
                 cv::LINE_AA);
    cv::polylines(out.drawing, poly, true, cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
    for (const auto& lm : out.annotations.parts[i].landmarks)
      for (const Point2& e : {lm.first, lm.second})
        cv::circle(out.drawing, cv::Point(static_cast<int>(e.x()), static_cast<int>(e.y())), 8,
                   cv::Scalar(20, 20, 20), cv::FILLED, cv::LINE_AA);
  }
  return out;
}

TriMesh ground_truth_solid(const GroundTruthCreature& creature) {
  std::vector<PartSurface> surfaces;
  for (const TruthPart& t : creature.parts) {
    PartSurface s;
    s.name = t.name;
    s.mesh = t.mesh;
    s.coords = t.mesh.V.leftCols<2>();
    surfaces.push_back(std::move(s));
  }
  UnionPartsOptions exact;
  exact.remesh_iterations = 0;
  exact.smoothing_iterations = 0;
  const UnionResult u = union_parts(surfaces, exact);
  return u.ok() ? u.mesh : TriMesh{};
}

}  // namespace cs::testing
