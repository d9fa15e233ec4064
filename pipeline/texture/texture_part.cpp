#include "pipeline/texture/texture_part.h"

namespace cs {

TexturedPart texture_part_from_visibility(const TriMesh& mesh, const Plane& plane,
                                          const std::vector<int>& mirror,
                                          const Eigen::MatrixX2d& harmonic_coords,
                                          const std::vector<std::uint8_t>& visible) {
  TexturedPart out;
  out.harmonic_coords = harmonic_coords;
  out.visible = visible;
  out.mirroring = mirror_texture_coords(mesh, plane, mirror, harmonic_coords, visible);
  if (!out.mirroring.ok()) {
    out.error = "texture: " + out.mirroring.error;
    return out;
  }
  out.coords = out.mirroring.coords;
  out.mirror_face = mirror_faces(mesh.F, mirror);
  out.ill_textured = ill_textured_faces(visible, out.mirror_face);

  const auto fside = face_sides(mesh.F, vertex_sides(mesh, plane, mirror));
  const int source = out.mirroring.source_side;
  const int num_faces = static_cast<int>(mesh.F.rows());
  out.corner_coords.resize(3 * num_faces, 2);
  for (int f = 0; f < num_faces; ++f) {
    const auto fs = static_cast<size_t>(f);
    const int m = out.mirror_face[fs];
    // The face whose seen texels `coords` gives f, and the alternative.
    const bool copied = source != 0 && fside[fs] == -source;
    const int supplier = copied ? m : f;
    const int alternative = copied ? f : m;
    const bool supplier_seen = supplier >= 0 && visible[static_cast<size_t>(supplier)];
    const bool alternative_seen = alternative >= 0 && visible[static_cast<size_t>(alternative)];
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (!supplier_seen && alternative_seen)
        out.corner_coords.row(3 * f + k) =
            harmonic_coords.row(copied ? v : mirror[static_cast<size_t>(v)]);
      else
        out.corner_coords.row(3 * f + k) = out.coords.row(v);
    }
  }
  return out;
}

TexturedPart texture_part(const TriMesh& mesh, const Plane& plane, const std::vector<int>& mirror,
                          const std::vector<ProjectionConstraint>& constraints, int drawing_width,
                          int drawing_height, const TexturePartOptions& options) {
  const HarmonicTextureCoords harmonic =
      harmonic_texture_coords(mesh, constraints, options.harmonic);
  if (!harmonic.ok()) {
    TexturedPart out;
    out.error = harmonic.error;
    return out;
  }
  const TexelVisibility visibility =
      texel_visibility(mesh, harmonic.coords, drawing_width, drawing_height, options.visibility);
  TexturedPart out =
      texture_part_from_visibility(mesh, plane, mirror, harmonic.coords, visibility.visible);
  out.unanchored_vertices = harmonic.unanchored_vertices;
  return out;
}

std::vector<TexturedPart> texture_parts(const std::vector<PartResult>& parts, int drawing_width,
                                        int drawing_height, const TexturePartOptions& options) {
  std::vector<TexturedPart> out(parts.size());
  std::vector<HarmonicTextureCoords> harmonic;
  TriMesh all;
  Eigen::MatrixX2d all_coords;
  int total_vertices = 0, total_faces = 0;
  for (const auto& p : parts) {
    harmonic.push_back(harmonic_texture_coords(p.mesh, p.constraints, options.harmonic));
    total_vertices += static_cast<int>(p.mesh.V.rows());
    total_faces += static_cast<int>(p.mesh.F.rows());
  }
  all.V.resize(total_vertices, 3);
  all.F.resize(total_faces, 3);
  all_coords.resize(total_vertices, 2);
  int v0 = 0, f0 = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    const auto& m = parts[i].mesh;
    const int nv = static_cast<int>(m.V.rows()), nf = static_cast<int>(m.F.rows());
    all.V.middleRows(v0, nv) = m.V;
    if (harmonic[i].ok())
      all.F.middleRows(f0, nf) = m.F.array() + v0;
    else
      all.F.middleRows(f0, nf).setConstant(v0);  // degenerate: rasterises nothing
    all_coords.middleRows(v0, nv) = harmonic[i].coords;
    v0 += nv;
    f0 += nf;
  }
  const TexelVisibility visibility =
      texel_visibility(all, all_coords, drawing_width, drawing_height, options.visibility);
  f0 = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    const int nf = static_cast<int>(parts[i].mesh.F.rows());
    if (!harmonic[i].ok()) {
      out[i].error = harmonic[i].error;
    } else {
      const std::vector<std::uint8_t> visible(visibility.visible.begin() + f0,
                                              visibility.visible.begin() + f0 + nf);
      out[i] = texture_part_from_visibility(parts[i].mesh, parts[i].plane, parts[i].mirror,
                                            harmonic[i].coords, visible);
      out[i].unanchored_vertices = harmonic[i].unanchored_vertices;
    }
    f0 += nf;
  }
  return out;
}

}  // namespace cs
