#include "pipeline/core/textured_mesh.h"

#include <algorithm>
#include <cmath>

namespace cs {

void for_each_texel(const TexturedMesh& mesh, const std::vector<int>& faces,
                    const std::function<void(int, int, int, float, float)>& fn) {
  const int W = mesh.texture.cols, H = mesh.texture.rows;
  for (int f : faces) {
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = {mesh.uv(mesh.face_uv(f, k), 0) * W, (1 - mesh.uv(mesh.face_uv(f, k), 1)) * H};
    const double det =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[2] - p[0]).x() * (p[1] - p[0]).y();
    if (std::abs(det) < 1e-12) continue;
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int x1 =
        std::min(W - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int y1 =
        std::min(H - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d d = Eigen::Vector2d(x + 0.5, y + 0.5) - p[0];
        const double b1 = (d.x() * (p[2] - p[0]).y() - d.y() * (p[2] - p[0]).x()) / det;
        const double b2 = ((p[1] - p[0]).x() * d.y() - (p[1] - p[0]).y() * d.x()) / det;
        if (b1 < 0 || b2 < 0 || b1 + b2 > 1) continue;
        fn(x, y, f, static_cast<float>(b1), static_cast<float>(b2));
      }
  }
}

}  // namespace cs
