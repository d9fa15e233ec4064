#include "pipeline/assemble_creature.h"

#include "pipeline/assembly/twin_texture_transfer.h"
#include "pipeline/core/polygon.h"

#include <chrono>
#include <limits>

namespace cs {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The orthographic projection of each vertex onto the drawing plane (drawing frame XY): the
// starting point of the part's texture map.
Eigen::MatrixX2d projected_coords(const TriMesh& mesh) { return mesh.V.leftCols<2>(); }

// Drawing-frame XY to the drawing image's (u, v).
Eigen::MatrixX2d to_image_coords(const Eigen::MatrixX2d& xy, int image_height) {
  Eigen::MatrixX2d uv = xy;
  uv.col(1) = static_cast<double>(image_height) - xy.col(1).array();
  return uv;
}

// Where a part joins its parent (drawing frame): the point of its outline nearest the centre of
// the two outlines' overlap (or nearest the parent's outline when they only touch).
Eigen::Vector2d junction_point(const Annotations& ann, int part) {
  const PartAnnotation& a = ann.parts[static_cast<size_t>(part)];
  const PartAnnotation& parent = ann.parts[static_cast<size_t>(std::max(a.parent, 0))];
  const auto centre = polygon::overlap_centroid(a.outline, parent.outline);
  Eigen::Vector2d best = a.outline.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& p : a.outline) {
    const double d =
        centre ? (p - *centre).norm() : polygon::distance_to_boundary(parent.outline, p);
    if (d < best_d) {
      best_d = d;
      best = p;
    }
  }
  return to_drawing_frame(best, ann.height);
}

}  // namespace

AssembledCreature assemble_creature(const Annotations& ann, const CreatureBuild& built,
                                    const AssembleOptions& options) {
  AssembledCreature out;
  auto t = std::chrono::steady_clock::now();
  std::vector<PartSurface> surfaces;
  surfaces.reserve(built.parts.size());
  for (const PartResult& part : built.parts) {
    PartSurface s;
    s.name = part.name;
    s.mesh = part.mesh;
    s.coords = projected_coords(part.mesh);
    surfaces.push_back(std::move(s));
  }
  // Far twins take the near twin's texture (paper 5.2).
  for (size_t i = 0; i < built.parts.size() && i < ann.parts.size(); ++i) {
    const int near = ann.parts[i].twin;
    if (near < 0 || near >= static_cast<int>(i)) continue;
    const TwinSide near_side =
        twin_side(built.parts[static_cast<size_t>(near)], surfaces[static_cast<size_t>(near)].coords,
                  junction_point(ann, near));
    const TwinSide far_side =
        twin_side(built.parts[i], surfaces[i].coords, junction_point(ann, static_cast<int>(i)));
    const TwinTransfer transfer = transfer_twin_texture(near_side, far_side, options.twin_transfer);
    if (!transfer.ok()) {
      out.warnings.push_back("part \"" + built.parts[i].name +
                             "\": keeps its own texture: the transfer from \"" +
                             built.parts[static_cast<size_t>(near)].name +
                             "\" failed: " + transfer.error);
      continue;
    }
    surfaces[i].coords = transfer.far_coords;
    surfaces[i].ill_textured.clear();  // it now shows the near twin's texture everywhere
  }
  for (PartSurface& s : surfaces) s.coords = to_image_coords(s.coords, ann.height);
  out.texture_ms = ms_since(t);

  UnionResult u = union_parts(surfaces, options.union_parts);
  out.union_ms = u.union_ms;
  out.smooth_ms = u.smooth_ms + u.coords_ms;
  if (!u.ok()) {
    out.error = u.error;
    out.parts_involved = u.parts_involved;
    return out;
  }
  if (!u.smoothed && built.parts.size() > 1)
    out.warnings.push_back("junctions left unsmoothed: smoothing them would fold the surface");
  out.mesh = std::move(u.mesh);
  out.image_coords = std::move(u.coords);
  out.ill_textured = std::move(u.ill_textured);
  out.face_part = std::move(u.face_part);
  out.smoothed = u.smoothed;
  out.checks = check_mesh(out.mesh);
  if (!out.checks.closed || !out.checks.manifold || !out.checks.consistently_oriented ||
      out.checks.self_intersections > 0 || out.checks.components != 1 || out.checks.volume <= 0) {
    out.error = "the joined creature is not a valid solid (closed " +
                std::to_string(out.checks.closed) + ", manifold " +
                std::to_string(out.checks.manifold) + ", " +
                std::to_string(out.checks.self_intersections) + " intersecting face pairs, " +
                std::to_string(out.checks.components) + " pieces)";
    for (const auto& p : built.parts) out.parts_involved.push_back(p.name);
  }
  return out;
}

}  // namespace cs
