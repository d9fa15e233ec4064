#include "pipeline/texture/mirror_texture.h"

#include <algorithm>
#include <array>
#include <map>

namespace cs {

std::string check_mirror_map(const std::vector<int>& mirror, int num_vertices) {
  if (static_cast<int>(mirror.size()) != num_vertices)
    return "mirror map has " + std::to_string(mirror.size()) + " entries for " +
           std::to_string(num_vertices) + " vertices";
  for (int v = 0; v < num_vertices; ++v) {
    const int m = mirror[static_cast<size_t>(v)];
    if (m < 0 || m >= num_vertices)
      return "mirror partner of vertex " + std::to_string(v) + " is out of range";
    if (mirror[static_cast<size_t>(m)] != v)
      return "mirror map is not an involution at vertex " + std::to_string(v);
  }
  return {};
}

std::vector<int> vertex_sides(const TriMesh& mesh, const Plane& plane,
                              const std::vector<int>& mirror) {
  const int n = static_cast<int>(mesh.V.rows());
  std::vector<int> side(static_cast<size_t>(n), 0);
  if (static_cast<int>(mirror.size()) != n) return side;
  for (int v = 0; v < n; ++v) {
    const int m = mirror[static_cast<size_t>(v)];
    if (m == v || m < 0 || m >= n) continue;
    const double d = plane.signed_distance(mesh.V.row(v).transpose()) -
                     plane.signed_distance(mesh.V.row(m).transpose());
    side[static_cast<size_t>(v)] = d > 0 ? 1 : (d < 0 ? -1 : 0);
  }
  return side;
}

std::vector<int> face_sides(const Eigen::MatrixX3i& F, const std::vector<int>& vertex_side) {
  std::vector<int> side(static_cast<size_t>(F.rows()), 0);
  for (int f = 0; f < F.rows(); ++f) {
    bool positive = false, negative = false;
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= static_cast<int>(vertex_side.size())) continue;
      positive |= vertex_side[static_cast<size_t>(v)] > 0;
      negative |= vertex_side[static_cast<size_t>(v)] < 0;
    }
    side[static_cast<size_t>(f)] = positive == negative ? 0 : (positive ? 1 : -1);
  }
  return side;
}

std::vector<int> mirror_faces(const Eigen::MatrixX3i& F, const std::vector<int>& mirror) {
  using Key = std::array<int, 3>;
  auto sorted = [](Key k) {
    std::sort(k.begin(), k.end());
    return k;
  };
  std::map<Key, int> face_of;
  for (int f = 0; f < F.rows(); ++f) face_of.emplace(sorted({F(f, 0), F(f, 1), F(f, 2)}), f);
  std::vector<int> out(static_cast<size_t>(F.rows()), -1);
  const int n = static_cast<int>(mirror.size());
  for (int f = 0; f < F.rows(); ++f) {
    Key k{};
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      const int v = F(f, c);
      ok &= v >= 0 && v < n;
      k[static_cast<size_t>(c)] = ok ? mirror[static_cast<size_t>(v)] : -1;
    }
    if (!ok) continue;
    const auto it = face_of.find(sorted(k));
    if (it != face_of.end()) out[static_cast<size_t>(f)] = it->second;
  }
  return out;
}

std::vector<std::uint8_t> ill_textured_faces(const std::vector<std::uint8_t>& visible,
                                             const std::vector<int>& mirror_face) {
  std::vector<std::uint8_t> ill(visible.size(), 0);
  for (size_t f = 0; f < visible.size(); ++f) {
    const int m = f < mirror_face.size() ? mirror_face[f] : -1;
    const bool mirror_seen =
        m >= 0 && static_cast<size_t>(m) < visible.size() && visible[static_cast<size_t>(m)];
    ill[f] = !visible[f] && !mirror_seen;
  }
  return ill;
}

MirrorTexture mirror_texture_coords(const TriMesh& mesh, const Plane& plane,
                                    const std::vector<int>& mirror, const Eigen::MatrixX2d& coords,
                                    const std::vector<std::uint8_t>& visible) {
  MirrorTexture out;
  out.coords = coords;
  const int n = static_cast<int>(mesh.V.rows());
  out.error = check_mirror_map(mirror, n);
  if (out.error.empty() && mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n))
    out.error = "the mesh has faces with invalid vertex indices";
  if (out.error.empty() && coords.rows() != n) out.error = "texture coordinates are not #V x 2";
  if (out.error.empty() && static_cast<int>(visible.size()) != mesh.F.rows())
    out.error = "visibility flags are not #F";
  if (!out.error.empty()) return out;

  const auto vside = vertex_sides(mesh, plane, mirror);
  const auto fside = face_sides(mesh.F, vside);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    if (!visible[static_cast<size_t>(f)] || fside[static_cast<size_t>(f)] == 0) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    (fside[static_cast<size_t>(f)] > 0 ? out.visible_area_positive : out.visible_area_negative) +=
        area;
  }
  if (out.visible_area_positive == 0 && out.visible_area_negative == 0) return out;
  out.source_side = out.visible_area_positive >= out.visible_area_negative ? 1 : -1;
  for (int v = 0; v < n; ++v)
    if (vside[static_cast<size_t>(v)] == -out.source_side)
      out.coords.row(v) = coords.row(mirror[static_cast<size_t>(v)]);
  return out;
}

}  // namespace cs
