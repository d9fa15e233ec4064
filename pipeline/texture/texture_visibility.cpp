#include "pipeline/texture/texture_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs {

TexelVisibility texel_visibility(const TriMesh& mesh, const Eigen::MatrixX2d& coords, int width,
                                 int height, const TexelVisibilityOptions& options) {
  TexelVisibility out;
  const int num_faces = static_cast<int>(mesh.F.rows());
  const int num_vertices = static_cast<int>(mesh.V.rows());
  width = std::max(width, 0);
  height = std::max(height, 0);
  out.owner = cv::Mat(height, width, CV_32S, cv::Scalar(-1));
  out.depth = cv::Mat(height, width, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  out.covered_texels.assign(static_cast<size_t>(num_faces), 0);
  out.owned_texels.assign(static_cast<size_t>(num_faces), 0);
  out.visible.assign(static_cast<size_t>(num_faces), 0);
  if (coords.rows() != num_vertices) return out;
  const double H = height;

  std::vector<double> signed_area(static_cast<size_t>(num_faces), 0.0);
  auto face_ok = [&](int f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v < 0 || v >= num_vertices || !coords.row(v).allFinite() || !std::isfinite(mesh.V(v, 2)))
        return false;
    }
    return true;
  };
  for (int f = 0; f < num_faces; ++f) {
    if (!face_ok(f)) continue;
    const Eigen::Vector2d a = coords.row(mesh.F(f, 0)), b = coords.row(mesh.F(f, 1)),
                          c = coords.row(mesh.F(f, 2));
    const Eigen::Vector2d ab = b - a, ac = c - a;
    const double area2 = ab.x() * ac.y() - ab.y() * ac.x();
    signed_area[static_cast<size_t>(f)] = area2;
    if (area2 == 0.0) continue;
    const double za = mesh.V(mesh.F(f, 0), 2), zb = mesh.V(mesh.F(f, 1), 2),
                 zc = mesh.V(mesh.F(f, 2), 2);
    // Texel centres (col + 0.5, H - row - 0.5) inside the triangle's bounding box.
    const double min_x = std::min({a.x(), b.x(), c.x()}), max_x = std::max({a.x(), b.x(), c.x()});
    const double min_y = std::min({a.y(), b.y(), c.y()}), max_y = std::max({a.y(), b.y(), c.y()});
    const int col0 = std::max(0, static_cast<int>(std::ceil(min_x - 0.5)));
    const int col1 = std::min(width - 1, static_cast<int>(std::floor(max_x - 0.5)));
    const int row0 = std::max(0, static_cast<int>(std::ceil(H - max_y - 0.5)));
    const int row1 = std::min(height - 1, static_cast<int>(std::floor(H - min_y - 0.5)));
    const double tolerance = 1e-12 * std::abs(area2);
    int covered = 0;
    for (int row = row0; row <= row1; ++row) {
      const double y = H - row - 0.5;
      auto* owner_row = out.owner.ptr<int>(row);
      auto* depth_row = out.depth.ptr<double>(row);
      for (int col = col0; col <= col1; ++col) {
        const double x = col + 0.5;
        // Barycentric weights by signed sub-areas (the sign of area2 cancels).
        const double wa = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area2;
        const double wb = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area2;
        const double wc = 1.0 - wa - wb;
        if (wa * std::abs(area2) < -tolerance || wb * std::abs(area2) < -tolerance ||
            wc * std::abs(area2) < -tolerance)
          continue;
        ++covered;
        const double z = wa * za + wb * zb + wc * zc;
        if (z > depth_row[col]) {
          depth_row[col] = z;
          owner_row[col] = f;
        }
      }
    }
    out.covered_texels[static_cast<size_t>(f)] = covered;
  }
  for (int row = 0; row < height; ++row) {
    const auto* owner_row = out.owner.ptr<int>(row);
    for (int col = 0; col < width; ++col)
      if (owner_row[col] >= 0) ++out.owned_texels[static_cast<size_t>(owner_row[col])];
  }
  auto depth_at = [&](int f, const Eigen::Vector2d& p) {
    const Eigen::Vector2d a = coords.row(mesh.F(f, 0)), b = coords.row(mesh.F(f, 1)),
                          c = coords.row(mesh.F(f, 2));
    const double area2 = signed_area[static_cast<size_t>(f)];
    const double wa =
        ((b.x() - p.x()) * (c.y() - p.y()) - (b.y() - p.y()) * (c.x() - p.x())) / area2;
    const double wb =
        ((c.x() - p.x()) * (a.y() - p.y()) - (c.y() - p.y()) * (a.x() - p.x())) / area2;
    return wa * mesh.V(mesh.F(f, 0), 2) + wb * mesh.V(mesh.F(f, 1), 2) +
           (1.0 - wa - wb) * mesh.V(mesh.F(f, 2), 2);
  };
  for (int f = 0; f < num_faces; ++f) {
    const auto fs = static_cast<size_t>(f);
    if (signed_area[fs] <= 0.0) continue;
    if (out.covered_texels[fs] > 0) {
      out.visible[fs] = out.owned_texels[fs] >=
                        options.min_owned_fraction * static_cast<double>(out.covered_texels[fs]);
      continue;
    }
    const Eigen::Vector2d centroid =
        (coords.row(mesh.F(f, 0)) + coords.row(mesh.F(f, 1)) + coords.row(mesh.F(f, 2))) / 3.0;
    const int col = static_cast<int>(std::floor(centroid.x()));
    const int row = static_cast<int>(std::floor(H - centroid.y()));
    if (col < 0 || col >= width || row < 0 || row >= height) continue;  // outside the drawing
    // The owner's Z at the centroid (its plane in texture space extended there), so that a sliver
    // beside its owner on a steep surface is compared at the same point, not at the texel centre.
    const double z =
        (mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2)) / 3.0;
    const int owner = out.owner.at<int>(row, col);
    out.visible[fs] =
        owner < 0 || owner == f || z >= depth_at(owner, centroid) - options.depth_tolerance;
  }
  return out;
}

}  // namespace cs
