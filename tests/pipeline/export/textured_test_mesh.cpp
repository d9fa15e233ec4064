#include "textured_test_mesh.h"

#include <cmath>
#include <numbers>

namespace cs::testing {

TexturedMesh textured_ellipsoid(const EllipsoidSpec& spec) {
  const int n = spec.rings, m = spec.segments;
  TexturedMesh out;
  out.mesh.V.resize(2 + (n - 1) * m, 3);
  const int north = 0, south = 1 + (n - 1) * m;
  const auto ring_vertex = [m](int i, int j) { return 1 + (i - 1) * m + (j % m); };
  out.mesh.V.row(north) = spec.centre + Eigen::Vector3d(0, spec.radii.y(), 0);
  out.mesh.V.row(south) = spec.centre - Eigen::Vector3d(0, spec.radii.y(), 0);
  for (int i = 1; i < n; ++i) {
    const double theta = std::numbers::pi * i / n;
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * std::numbers::pi * j / m;
      out.mesh.V.row(ring_vertex(i, j)) =
          spec.centre + Eigen::Vector3d(spec.radii.x() * std::sin(theta) * std::cos(phi),
                                        spec.radii.y() * std::cos(theta),
                                        spec.radii.z() * std::sin(theta) * std::sin(phi));
    }
  }
  // uv grid (rings + 1) x (segments + 1); the pole rows sit mid-segment.
  out.uv.resize((n + 1) * (m + 1), 2);
  const auto uv_index = [m](int i, int j) { return i * (m + 1) + j; };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j) {
      const double u = (i == 0 || i == n) ? (j + 0.5) / m : static_cast<double>(j) / m;
      out.uv.row(uv_index(i, j)) << u, 1.0 - static_cast<double>(i) / n;
    }
  const int num_faces = 2 * m * (n - 1);
  out.mesh.F.resize(num_faces, 3);
  out.face_uv.resize(num_faces, 3);
  int f = 0;
  const auto add = [&](int a, int b, int c, int ta, int tb, int tc) {
    out.mesh.F.row(f) << a, b, c;
    out.face_uv.row(f) << ta, tb, tc;
    ++f;
  };
  for (int j = 0; j < m; ++j) {
    add(north, ring_vertex(1, j + 1), ring_vertex(1, j), uv_index(0, j), uv_index(1, j + 1),
        uv_index(1, j));
    for (int i = 1; i < n - 1; ++i) {
      add(ring_vertex(i, j), ring_vertex(i, j + 1), ring_vertex(i + 1, j), uv_index(i, j),
          uv_index(i, j + 1), uv_index(i + 1, j));
      add(ring_vertex(i, j + 1), ring_vertex(i + 1, j + 1), ring_vertex(i + 1, j),
          uv_index(i, j + 1), uv_index(i + 1, j + 1), uv_index(i + 1, j));
    }
    add(ring_vertex(n - 1, j), ring_vertex(n - 1, j + 1), south, uv_index(n - 1, j),
        uv_index(n - 1, j + 1), uv_index(n, j));
  }
  const int size = spec.texture_size;
  out.texture.create(size, size, CV_8UC3);
  const int cell = std::max(1, size / 8);
  for (int row = 0; row < size; ++row)
    for (int col = 0; col < size; ++col) {
      const bool dark = ((row / cell) + (col / cell)) % 2 == 0;
      out.texture.at<cv::Vec3b>(row, col) =
          cv::Vec3b(static_cast<uchar>(255 * col / std::max(1, size - 1)),
                    static_cast<uchar>(255 - 255 * row / std::max(1, size - 1)),
                    static_cast<uchar>(dark ? 40 : 230));
    }
  out.ill_textured.assign(static_cast<size_t>(num_faces), 0);
  return out;
}

}  // namespace cs::testing
