// Which texels a small triangle covers, shared by the CPU disc voter and the EGL voter's face map
// so that both backends vote on exactly the same texels.
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace cs {

// The continuous texel position (x right, y down from the top row) of uv row `uv_row` in a
// width x height atlas.
inline Eigen::Vector2f texel_of(const TexturedMesh& mesh, int uv_row, int width, int height) {
  return {static_cast<float>(mesh.uv(uv_row, 0) * width),
          static_cast<float>((1.0 - mesh.uv(uv_row, 1)) * height)};
}

// Texel bounds [x0, x1] x [y0, y1] (inclusive) whose centres (x + 0.5, y + 0.5) the triangle
// a, b, c (continuous texel coordinates) may hold, clipped to [x_lo, x_hi) x [y_lo, y_hi).
// Empty (x0 > x1 or y0 > y1) when nothing is left or the triangle is degenerate.
struct TexelBounds {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const { return x0 > x1 || y0 > y1; }
};

inline float texel_triangle_det(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                                const Eigen::Vector2f& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
}

inline TexelBounds texel_bounds(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                                const Eigen::Vector2f& c, int x_lo, int y_lo, int x_hi, int y_hi) {
  if (std::abs(texel_triangle_det(a, b, c)) < 1e-12f) return {};
  TexelBounds r;
  r.x0 = std::max(x_lo, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}) - 0.5f)));
  r.x1 = std::min(x_hi - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}) - 0.5f)));
  r.y0 = std::max(y_lo, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}) - 0.5f)));
  r.y1 = std::min(y_hi - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}) - 0.5f)));
  return r;
}

// Calls fn(x, y, b0, b1, b2) for the texel centres inside the triangle within `bounds`
// (from texel_bounds), with the centre's barycentric coordinates. A bounding-box scan: the
// triangles are a few texels across, where per-row span set-up costs more than it saves.
template <typename Fn>
void rasterise_texels(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
                      const TexelBounds& bounds, Fn&& fn) {
  if (bounds.empty()) return;
  const float det = texel_triangle_det(a, b, c);
  for (int y = bounds.y0; y <= bounds.y1; ++y) {
    for (int x = bounds.x0; x <= bounds.x1; ++x) {
      const float px = static_cast<float>(x) + 0.5f - a.x(),
                  py = static_cast<float>(y) + 0.5f - a.y();
      const float b1 = (px * (c.y() - a.y()) - py * (c.x() - a.x())) / det;
      const float b2 = ((b.x() - a.x()) * py - (b.y() - a.y()) * px) / det;
      const float b0 = 1.0f - b1 - b2;
      if (b0 < -1e-6f || b1 < -1e-6f || b2 < -1e-6f) continue;
      fn(x, y, b0, b1, b2);
    }
  }
}

// texel_bounds and rasterise_texels in one call.
template <typename Fn>
void rasterise_texels(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
                      int x_lo, int y_lo, int x_hi, int y_hi, Fn&& fn) {
  rasterise_texels(a, b, c, texel_bounds(a, b, c, x_lo, y_lo, x_hi, y_hi), fn);
}

}  // namespace cs
