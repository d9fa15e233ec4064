#include "pipeline/assembly/position_parts.h"

#include "pipeline/assembly/union_parts.h"
#include "pipeline/core/polygon.h"

#include <cmath>
#include <limits>

namespace cs {
namespace {

// The centre of the overlap of two outlines (image frame) in the drawing frame; when they do not
// overlap, the child's outline point nearest the parent's outline.
Eigen::Vector2d overlap_centre(const PartAnnotation& child, const PartAnnotation& parent,
                               int image_height) {
  if (const auto c = polygon::overlap_centroid(child.outline, parent.outline))
    return to_drawing_frame(*c, image_height);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d nearest = child.outline.front();
  for (const auto& p : child.outline) {
    const double d = polygon::distance_to_boundary(parent.outline, p);
    if (d < best) {
      best = d;
      nearest = p;
    }
  }
  return to_drawing_frame(nearest, image_height);
}

// Translation along Z that puts the part's plane through `anchor`.
double dz_through(const PartResult& part, const Eigen::Vector3d& anchor, double min_normal_z) {
  const Plane& plane = part.plane;
  if (std::abs(plane.normal.z()) < min_normal_z) return anchor.z() - part.pivot.z();
  // The moved plane is n . x + offset - n.z dz = 0; it holds at the anchor.
  return plane.signed_distance(anchor) / plane.normal.z();
}

}  // namespace

const char* to_string(PartPlacement::Rule rule) {
  switch (rule) {
    case PartPlacement::Rule::kRoot:
      return "root";
    case PartPlacement::Rule::kIntersecting:
      return "intersects parent";
    case PartPlacement::Rule::kCentral:
      return "central";
    case PartPlacement::Rule::kBiasedNear:
      return "biased (near twin)";
    case PartPlacement::Rule::kBiasedFar:
      return "biased (far twin)";
    case PartPlacement::Rule::kNoOverlap:
      return "no crossing with parent";
  }
  return "?";
}

void translate_part_along_z(PartResult& part, double dz) {
  if (dz == 0.0) return;
  part.mesh.V.col(2).array() += dz;
  part.plane.offset -= part.plane.normal.z() * dz;
  part.pivot.z() += dz;
}

std::vector<PartPlacement> position_parts(const Annotations& ann, std::vector<PartResult>& parts,
                                          const PositionPartsOptions& options) {
  const int n = static_cast<int>(std::min(parts.size(), ann.parts.size()));
  std::vector<PartPlacement> placements(static_cast<size_t>(n));
  // Which earlier part has this one as its far twin: near twins are positioned biased too.
  std::vector<int> far_twin(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i)
    if (const int t = ann.parts[static_cast<size_t>(i)].twin; t >= 0 && t < n)
      far_twin[static_cast<size_t>(t)] = i;

  for (int i = 0; i < n; ++i) {
    const PartAnnotation& a = ann.parts[static_cast<size_t>(i)];
    PartResult& part = parts[static_cast<size_t>(i)];
    PartPlacement& placement = placements[static_cast<size_t>(i)];
    const int k = a.parent;
    if (k >= 0 && k < i) {
      const PartResult& parent = parts[static_cast<size_t>(k)];
      Eigen::Vector2d xy = overlap_centre(a, ann.parts[static_cast<size_t>(k)], ann.height);
      std::vector<double> depths = surface_depths_along_z(parent.mesh, xy);
      if (depths.empty()) {
        // The outlines barely meet: walk from there toward the parent's middle until the line
        // meets the parent's surface.
        const Eigen::Vector2d middle = parent.mesh.V.leftCols<2>().colwise().mean().transpose();
        const Eigen::Vector2d start = xy;
        for (int step = 1; step <= 40 && depths.empty(); ++step) {
          xy = start + (middle - start) * (step / 40.0);
          depths = surface_depths_along_z(parent.mesh, xy);
        }
      }
      const bool near_twin = far_twin[static_cast<size_t>(i)] >= 0;
      const bool far = a.twin >= 0;
      if (depths.empty()) {
        // The line misses the parent (outlines only touch): keep the part where it is; the union
        // will say whether it joins.
        placement.rule = PartPlacement::Rule::kNoOverlap;
      } else if (near_twin || far) {
        std::optional<double> z;
        if (!far) {
          z = depths.front();
        } else {
          // The far twin: first crossing on the other side of the parent's plane from the near
          // twin's anchor (or from the near twin's plane point, when it had no anchor).
          const PartResult& near = parts[static_cast<size_t>(a.twin)];
          const auto& near_anchor = placements[static_cast<size_t>(a.twin)].anchor;
          const Eigen::Vector3d reference = near_anchor ? *near_anchor : near.pivot;
          const double near_side = parent.plane.signed_distance(reference);
          for (double d : depths) {
            const double side = parent.plane.signed_distance(Eigen::Vector3d(xy.x(), xy.y(), d));
            if (side * near_side < 0 || (near_side == 0 && side < 0)) {
              z = d;
              break;
            }
          }
          if (!z) z = depths.back();  // the parent's plane does not separate them: farthest
        }
        placement.rule = far ? PartPlacement::Rule::kBiasedFar : PartPlacement::Rule::kBiasedNear;
        placement.anchor = Eigen::Vector3d(xy.x(), xy.y(), *z);
        placement.dz = dz_through(part, *placement.anchor, options.min_normal_z);
        // On a thin rim of the parent the surface point can leave a twin just touching it; the
        // parent's middle depth there always joins them.
        TriMesh moved = part.mesh;
        moved.V.col(2).array() += placement.dz;
        if (depths.size() >= 2 && !solids_intersect(moved, parent.mesh)) {
          placement.anchor->z() = 0.5 * (depths[0] + depths[1]);
          placement.dz = dz_through(part, *placement.anchor, options.min_normal_z);
          placement.biased_fallback = true;
        }
      } else if (solids_intersect(part.mesh, parent.mesh)) {
        placement.rule = PartPlacement::Rule::kIntersecting;
      } else {
        const double d = depths.size() >= 2 ? 0.5 * (depths[0] + depths[1]) : depths[0];
        placement.rule = PartPlacement::Rule::kCentral;
        placement.anchor = Eigen::Vector3d(xy.x(), xy.y(), d);
        placement.dz = dz_through(part, *placement.anchor, options.min_normal_z);
      }
    }
    placement.dz += a.depth_offset;
    translate_part_along_z(part, placement.dz);
  }
  return placements;
}

}  // namespace cs
