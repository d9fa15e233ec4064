#include "tests/pipeline/print/generated_toy.h"

#include <cmath>
#include <map>

namespace cs::testing {

std::array<std::uint8_t, 3> toy_colour(const Eigen::Vector3d& rel, bool printable_only) {
  const std::array<std::uint8_t, 3> red{205, 45, 40}, blue{30, 80, 180}, green{50, 140, 60},
      yellow{245, 200, 60};
  const double eps = 1e-6;
  if (rel.z() > kToyHalf - eps) {  // front
    if (std::hypot(rel.x() + 30, rel.y() + 40) < 30) return green;
    if (!printable_only && std::hypot(rel.x() - 50, rel.y() - 50) < 4) return yellow;
  }
  if (!printable_only && rel.x() > kToyHalf - eps && std::abs(rel.z() - 12.5) < 2.5 &&
      rel.y() > -60 && rel.y() < 40)
    return yellow;
  if (rel.y() > kToyHalf - eps) {  // top: a yellow blob with a thin tail
    if (std::abs(rel.x() - 40) < 20 && std::abs(rel.z() + 40) < 20) return yellow;
    if (!printable_only && rel.x() >= 60 && rel.x() < 95 && rel.z() > -45 && rel.z() < -40)
      return yellow;
  }
  if (rel.z() < -kToyHalf + eps && std::abs(rel.x()) < 30 && std::abs(rel.y() + 20) < 30)
    return yellow;
  return rel.y() > 13.7 ? red : blue;
}

std::vector<Filament> toy_filaments() {
  return {{"red", {211, 47, 47}},
          {"blue", {21, 101, 192}},
          {"green", {46, 125, 50}},
          {"yellow", {251, 192, 45}},
          {"white", {250, 250, 250}}};
}

TexturedMesh make_toy_cube(int n, int tile) {
  TexturedMesh out;
  const Eigen::Vector3d centre(kToyCentre, kToyCentre, 0);
  std::vector<Eigen::Vector3d> positions;
  std::map<std::array<long, 3>, int> weld;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const std::array<long, 3> key{std::lround(p.x() * 1e4), std::lround(p.y() * 1e4),
                                  std::lround(p.z() * 1e4)};
    auto [it, inserted] = weld.emplace(key, static_cast<int>(positions.size()));
    if (inserted) positions.push_back(p);
    return it->second;
  };
  std::vector<std::array<int, 3>> faces, face_uvs;
  std::vector<Eigen::Vector2d> uvs;
  out.texture.create(2 * tile, 3 * tile, CV_8UC3);
  for (int side = 0; side < 6; ++side) {
    const int axis = side / 2;
    const double sign = side % 2 == 0 ? 1.0 : -1.0;
    int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;  // e_u x e_v = e_axis
    if (sign < 0) std::swap(u_axis, v_axis);
    auto point = [&](double a, double b) {  // a, b in [0, 1]
      Eigen::Vector3d rel = Eigen::Vector3d::Zero();
      rel[axis] = sign * kToyHalf;
      rel[u_axis] = -kToyHalf + 2 * kToyHalf * a;
      rel[v_axis] = -kToyHalf + 2 * kToyHalf * b;
      return rel;
    };
    const int tx = (side % 3) * tile, ty = (side / 3) * tile;  // tile origin, texels
    // Texture: texel (col, row) of the tile shows the surface point it maps to.
    for (int row = 0; row < tile; ++row)
      for (int col = 0; col < tile; ++col) {
        const double a = (col + 0.5) / tile, b = 1.0 - (row + 0.5) / tile;
        const auto c = toy_colour(point(a, b));
        out.texture.at<cv::Vec3b>(ty + row, tx + col) = cv::Vec3b(c[2], c[1], c[0]);
      }
    auto uv_of = [&](double a, double b) {
      const double col = tx + a * tile, row = ty + (1.0 - b) * tile;
      uvs.emplace_back(col / out.texture.cols, 1.0 - row / out.texture.rows);
      return static_cast<int>(uvs.size()) - 1;
    };
    std::vector<int> grid_v((n + 1) * (n + 1)), grid_uv((n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        grid_v[j * (n + 1) + i] = vertex(centre + point(double(i) / n, double(j) / n));
        grid_uv[j * (n + 1) + i] = uv_of(double(i) / n, double(j) / n);
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
        faces.push_back({grid_v[a], grid_v[b], grid_v[c]});
        face_uvs.push_back({grid_uv[a], grid_uv[b], grid_uv[c]});
        faces.push_back({grid_v[a], grid_v[c], grid_v[d]});
        face_uvs.push_back({grid_uv[a], grid_uv[c], grid_uv[d]});
      }
  }
  out.mesh.V.resize(static_cast<long>(positions.size()), 3);
  for (std::size_t v = 0; v < positions.size(); ++v) out.mesh.V.row(v) = positions[v].transpose();
  out.mesh.F.resize(static_cast<long>(faces.size()), 3);
  out.face_uv.resize(static_cast<long>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      out.mesh.F(f, k) = faces[f][k];
      out.face_uv(f, k) = face_uvs[f][k];
    }
  out.uv.resize(static_cast<long>(uvs.size()), 2);
  for (std::size_t i = 0; i < uvs.size(); ++i) out.uv.row(i) = uvs[i].transpose();
  return out;
}

}  // namespace cs::testing
