#include "pipeline/assembly/position_parts.h"

#include "pipeline/assembly/union_parts.h"
#include "pipeline/core/polygon.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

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

// The mesh moved by t.
TriMesh moved_by(const TriMesh& mesh, const Eigen::Vector3d& t) {
  TriMesh out = mesh;
  out.V.rowwise() += t.transpose();
  return out;
}

// The share s of `move` after which the part just meets the parent and reaches overlap_px into
// it (s = 1 meets it, s = 0 does not): bisection on the boundary, then a little further.
double touching_share(const TriMesh& part, const TriMesh& parent, const Eigen::Vector3d& move,
                      const PositionPartsOptions& o) {
  double in = 1.0, out = 0.0;
  for (int step = 0; step < o.touch_bisections; ++step) {
    const double mid = 0.5 * (in + out);
    (solids_intersect(moved_by(part, mid * move), parent) ? in : out) = mid;
  }
  const double length = move.norm();
  return length > 0 ? std::min(1.0, in + o.touch_overlap_px / length) : 1.0;
}

// Depth of the parent's middle along the line of sight through the centre of their overlap.
std::optional<double> parent_middle_depth(const PartAnnotation& a, const PartAnnotation& pa,
                                          const PartResult& parent, int image_height) {
  const Eigen::Vector2d xy = overlap_centre(a, pa, image_height);
  const std::vector<double> depths = surface_depths_along_z(parent.mesh, xy);
  if (depths.size() < 2) return std::nullopt;
  return 0.5 * (depths[0] + depths[1]);
}

// The move that joins a part to its parent when the rules and its depth_offset leave it apart,
// and what it says: the offset pulled back; else a move along the view to the parent's middle
// depth; else (the outlines do not overlap) a move toward the parent's centre.
std::pair<Eigen::Vector3d, std::string> joining_move(const Annotations& ann, int i,
                                                     const PartResult& part,
                                                     const PartResult& parent) {
  const PartAnnotation& a = ann.parts[static_cast<size_t>(i)];
  const Eigen::Vector3d back(0, 0, -a.depth_offset);
  if (a.depth_offset != 0.0 && solids_intersect(moved_by(part.mesh, back), parent.mesh))
    return {back, "depth_offset pushed it off its parent: pulled back"};
  const Eigen::Vector3d centre = part.mesh.V.colwise().mean().transpose();
  const auto middle =
      parent_middle_depth(a, ann.parts[static_cast<size_t>(a.parent)], parent, ann.height);
  const Eigen::Vector3d along_view(0, 0, middle ? *middle - centre.z() : 0.0);
  if (middle && solids_intersect(moved_by(part.mesh, along_view), parent.mesh))
    return {along_view, "its depth left it apart from its parent: moved along the view"};
  const Eigen::Vector3d parent_centre = parent.mesh.V.colwise().mean().transpose();
  return {parent_centre - centre, "its outline does not reach its parent: moved toward it"};
}

// Rounded to 0.1, and never "-0.0".
double tenths(double x) { return std::round(10.0 * x) / 10.0 + 0.0; }

// A part that does not meet its parent is moved until it reaches just inside it, with a note.
void keep_touching_parent(const Annotations& ann, int i, const std::vector<PartResult>& parts,
                          PartResult& part, PartPlacement& placement,
                          const PositionPartsOptions& o) {
  const int k = ann.parts[static_cast<size_t>(i)].parent;
  if (k < 0 || k >= i) return;
  const PartResult& parent = parts[static_cast<size_t>(k)];
  if (solids_intersect(part.mesh, parent.mesh)) return;
  const auto [move, why] = joining_move(ann, i, part, parent);
  const Eigen::Vector3d t = touching_share(part.mesh, parent.mesh, move, o) * move;
  translate_part(part, t);
  placement.dz += t.z();
  char what[160];
  std::snprintf(what, sizeof what, "%s by (%.1f, %.1f, %.1f) px so that they overlap", why.c_str(),
                tenths(t.x()), tenths(t.y()), tenths(t.z()));
  placement.fallbacks.push_back(what);
}

// The move along Z that makes the part's plane the parent's, when their normals agree within
// coplanar_deg and the plane is not seen edge-on; nullopt otherwise.
std::optional<double> coplanar_dz(const PartResult& part, const PartResult& parent,
                                  const PositionPartsOptions& o) {
  const Plane& p = part.plane;
  Plane q = parent.plane;
  if (p.normal.dot(q.normal) < 0) {
    q.normal = -q.normal;
    q.offset = -q.offset;
  }
  if (!o.share_parent_plane || p.normal.dot(q.normal) < std::cos(o.coplanar_deg * M_PI / 180.0) ||
      std::abs(p.normal.z()) < o.min_normal_z)
    return std::nullopt;
  // Moved by dz, the plane is n . x + offset - n.z dz = 0.
  return (p.offset - q.offset) / p.normal.z();
}

}  // namespace

const char* to_string(PartPlacement::Rule rule) {
  switch (rule) {
    case PartPlacement::Rule::kRoot:
      return "root";
    case PartPlacement::Rule::kIntersecting:
      return "intersects parent";
    case PartPlacement::Rule::kCoplanar:
      return "the parent's plane";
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
  translate_part(part, Eigen::Vector3d(0, 0, dz));
}

void translate_part(PartResult& part, const Eigen::Vector3d& t) {
  part.mesh.V.rowwise() += t.transpose();
  part.plane.offset -= part.plane.normal.dot(t);
  part.pivot += t;
  for (ProjectionConstraint& c : part.constraints) c.target += t.head<2>();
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
    bool meets_parent = false;  // the rule below already found the part meeting its parent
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
        if (depths.size() >= 2 &&
            !solids_intersect(moved_by(part.mesh, Eigen::Vector3d(0, 0, placement.dz)),
                              parent.mesh)) {
          placement.anchor->z() = 0.5 * (depths[0] + depths[1]);
          placement.dz = dz_through(part, *placement.anchor, options.min_normal_z);
          placement.biased_fallback = true;
        }
      } else if (const auto dz = coplanar_dz(part, parent, options);
                 dz &&
                 solids_intersect(moved_by(part.mesh, Eigen::Vector3d(0, 0, *dz)), parent.mesh)) {
        // The same plane as the parent's: the creature's one plane of symmetry (a head, neck or
        // tail on the body's), so the two planes are made one, where that keeps them joined (a
        // near-frontal plane turns a small offset in the drawing into a long move along Z).
        placement.rule = PartPlacement::Rule::kCoplanar;
        placement.dz = *dz;
        meets_parent = true;
      } else if (solids_intersect(part.mesh, parent.mesh)) {
        placement.rule = PartPlacement::Rule::kIntersecting;
        meets_parent = true;
      } else {
        const double d = depths.size() >= 2 ? 0.5 * (depths[0] + depths[1]) : depths[0];
        placement.rule = PartPlacement::Rule::kCentral;
        placement.anchor = Eigen::Vector3d(xy.x(), xy.y(), d);
        placement.dz = dz_through(part, *placement.anchor, options.min_normal_z);
      }
    }
    placement.dz += a.depth_offset;
    translate_part_along_z(part, placement.dz);
    if (!meets_parent || a.depth_offset != 0.0)
      keep_touching_parent(ann, i, parts, part, placement, options);
  }
  return placements;
}

}  // namespace cs
