#include "pipeline/assemble_creature.h"

#include "pipeline/assembly/twin_texture_transfer.h"
#include "pipeline/core/polygon.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace cs {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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

void note_shift(const std::string& part, const char* why, double shift_px, AssembledCreature& out) {
  char what[128];
  std::snprintf(what, sizeof what, "shifted by %g px %s", shift_px, why);
  out.part_fallbacks.push_back({part, what, shift_px >= 0.5});
  out.warnings.push_back("part \"" + part + "\": " + what);
}

// The step toward the parent's centre of `s.name`'s part, `length` px long (zero if unknown).
Eigen::RowVector3d toward_parent(const std::vector<PartSurface>& surfaces, const Annotations& ann,
                                 const PartSurface& s, double length) {
  for (size_t i = 0; i < surfaces.size() && i < ann.parts.size(); ++i) {
    const int parent = ann.parts[i].parent;
    if (surfaces[i].name != s.name || parent < 0) continue;
    const Eigen::RowVector3d d =
        surfaces[static_cast<size_t>(parent)].mesh.V.colwise().mean() - s.mesh.V.colwise().mean();
    return d.norm() > 0 ? Eigen::RowVector3d(length * d.normalized()) : Eigen::RowVector3d::Zero();
  }
  return Eigen::RowVector3d::Zero();
}

// The union, and the checks of its mesh in `checks`. Surfaces that meet along a shared face or in
// a single point defeat it: corefinement fails, or the parts only graze, or the exact union,
// rounded to doubles, leaves faces a hair apart crossing. Each retry is a fallback: the part that
// failed is shifted by 0.001, 0.01 and 0.1 px (moved 1, 3 and 6 px toward its parent when it
// only grazes it), and every part but the root by as much when faces cross.
UnionResult union_with_shifts(std::vector<PartSurface>& surfaces, const Annotations& ann,
                              const UnionPartsOptions& options, AssembledCreature& out,
                              MeshChecks& checks) {
  UnionResult u = union_parts(surfaces, options);
  const double shifts[] = {1e-3, 1e-2, 1e-1}, moves[] = {1.0, 3.0, 6.0};
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double shift_px = shifts[attempt];
    if (u.ok()) {
      checks = check_mesh(u.mesh);
      if (is_one_clean_solid(checks) || surfaces.size() < 2) return u;
      for (size_t i = 1; i < surfaces.size(); ++i) {
        const double t = static_cast<double>(i);
        surfaces[i].mesh.V.rowwise() +=
            shift_px * Eigen::RowVector3d(std::cos(t), std::sin(t), 0.7).normalized();
        note_shift(surfaces[i].name, "so that the union has no crossing faces", shift_px, out);
      }
    } else {
      const auto part = std::find_if(surfaces.begin(), surfaces.end(), [&](const PartSurface& s) {
        return u.parts_involved.size() == 1 && s.name == u.parts_involved.front();
      });
      if (part == surfaces.end()) return u;
      if (u.separate_piece) {
        part->mesh.V.rowwise() += toward_parent(surfaces, ann, *part, moves[attempt]);
        note_shift(part->name, "toward its parent: it only grazed it", moves[attempt], out);
      } else {
        part->mesh.V.rowwise() += shift_px * Eigen::RowVector3d(0.31, 0.53, 0.79).normalized();
        note_shift(part->name, "so that the union can join it", shift_px, out);
      }
    }
    u = union_parts(surfaces, options);
  }
  if (u.ok()) checks = check_mesh(u.mesh);
  return u;
}

}  // namespace

AssembledCreature assemble_creature(const Annotations& ann, const cv::Mat& drawing,
                                    const CreatureBuild& built, const AssembleOptions& options) {
  AssembledCreature out;
  auto t = std::chrono::steady_clock::now();
  // Paper 4.3, every part seen together so that a part covered by another loses those texels.
  const std::vector<TexturedPart> textured =
      texture_parts(built.parts, ann.width, ann.height, options.texture);
  std::vector<PartSurface> surfaces(built.parts.size());
  for (size_t i = 0; i < built.parts.size(); ++i) {
    PartSurface& s = surfaces[i];
    s.name = built.parts[i].name;
    s.mesh = built.parts[i].mesh;
    if (i < textured.size() && textured[i].ok()) {
      s.coords = textured[i].corner_coords;
      s.ill_textured = textured[i].ill_textured;
    } else {
      out.error = "part \"" + s.name + "\": texturing failed: " +
                  (i < textured.size() ? textured[i].error : std::string("no result"));
      out.parts_involved = {s.name};
      return out;
    }
  }
  // Far twins take the near twin's texture (paper 5.2).
  for (size_t i = 0; i < built.parts.size() && i < ann.parts.size(); ++i) {
    const int near = ann.parts[i].twin;
    if (near < 0 || near >= static_cast<int>(i)) continue;
    const TwinSide near_side =
        twin_side(built.parts[static_cast<size_t>(near)],
                  textured[static_cast<size_t>(near)].coords, junction_point(ann, near));
    const TwinSide far_side =
        twin_side(built.parts[i], textured[i].coords, junction_point(ann, static_cast<int>(i)));
    const TwinTransfer transfer = transfer_twin_texture(near_side, far_side, options.twin_transfer);
    if (!transfer.ok()) {
      out.warnings.push_back(
          "part \"" + built.parts[i].name + "\" keeps its own texture: the transfer from \"" +
          built.parts[static_cast<size_t>(near)].name + "\" failed: " + transfer.error);
      continue;
    }
    surfaces[i].coords = transfer.far_coords;
    // It shows the near twin's texture now: ill where the near twin is ill, i.e. on neither
    // twin's seen surface; the near twin's ill faces are few (its unseen, unmirrored rim).
    surfaces[i].ill_textured.assign(static_cast<size_t>(built.parts[i].mesh.F.rows()), 0);
  }
  out.texture_ms = ms_since(t);

  UnionResult u = union_with_shifts(surfaces, ann, options.union_parts, out, out.checks);
  out.union_ms = u.union_ms;
  out.smooth_ms = u.smooth_ms + u.coords_ms;
  if (!u.ok()) {
    out.error = u.error;
    out.parts_involved = u.parts_involved;
    return out;
  }
  if (!u.smoothed && built.parts.size() > 1)
    out.warnings.push_back("junctions left unsmoothed: smoothing them would fold the surface");
  out.face_part = std::move(u.face_part);
  out.smoothed = u.smoothed;
  if (!is_one_clean_solid(out.checks)) {
    out.error = "the joined creature is not a valid solid (closed " +
                std::to_string(out.checks.closed) + ", manifold " +
                std::to_string(out.checks.manifold) + ", " +
                std::to_string(out.checks.self_intersections) + " intersecting face pairs, " +
                std::to_string(out.checks.components) + " pieces)";
    for (const auto& p : built.parts) out.parts_involved.push_back(p.name);
    return out;
  }

  t = std::chrono::steady_clock::now();
  TextureAtlas atlas =
      pack_texture_atlas_corners(u.mesh, u.corner_coords, u.ill_textured, drawing, options.atlas);
  out.texture_ms += ms_since(t);
  if (!atlas.ok()) {
    out.error = "texture atlas: " + atlas.error;
    return out;
  }
  out.textured = std::move(atlas.textured);
  out.atlas = atlas.layout;
  return out;
}

}  // namespace cs
