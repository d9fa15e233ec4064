#include "pipeline/assemble_creature.h"

#include <chrono>

namespace cs {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The orthographic projection of each vertex into the drawing image: the starting point of the
// part's texture map.
Eigen::MatrixX2d projected_image_coords(const TriMesh& mesh, int image_height) {
  Eigen::MatrixX2d uv(mesh.V.rows(), 2);
  uv.col(0) = mesh.V.col(0);
  uv.col(1) = static_cast<double>(image_height) - mesh.V.col(1).array();
  return uv;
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
    s.coords = projected_image_coords(part.mesh, ann.height);
    surfaces.push_back(std::move(s));
  }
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
