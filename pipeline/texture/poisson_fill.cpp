#include "pipeline/texture/poisson_fill.h"

#include "pipeline/texture/screened_poisson.h"

#include <algorithm>
#include <cmath>

namespace cs {

namespace {

struct Nearest {
  float distance = 1e30f;
  int face = -1;
  float b[3] = {0, 0, 0};
  int edge = -1;  // -1 inside; else the face's edge (k, k+1) the texel lies beyond
  float t = 0;    // position along that edge
};

}  // namespace

TargetTexels target_texels(const TargetParameterization& param,
                           const std::vector<std::uint8_t>& target_faces,
                           const SurfaceTexture& source, float gutter) {
  TargetTexels out;
  const TexturedMesh& mesh = param.mesh;
  const int W = mesh.texture.cols, H = mesh.texture.rows;
  cv::Rect roi;
  for (const auto& c : param.charts) roi = roi.area() ? (roi | c.rect) : c.rect;
  roi &= cv::Rect(0, 0, W, H);
  out.roi = roi;
  out.index = cv::Mat(roi.size(), CV_32S, cv::Scalar(-1));
  if (roi.area() <= 0) return out;
  std::vector<Nearest> nearest(static_cast<size_t>(roi.area()));
  const Eigen::MatrixX3i adjacency = face_adjacency(mesh.mesh.F);
  const int reach = static_cast<int>(std::ceil(gutter)) + 1;
  for (const auto& chart : param.charts) {
    for (int f : chart.faces) {
      Eigen::Vector2f p[3];
      for (int k = 0; k < 3; ++k) {
        const int r = mesh.face_uv(f, k);
        p[k] = {static_cast<float>(mesh.uv(r, 0) * W - roi.x),
                static_cast<float>((1.0 - mesh.uv(r, 1)) * H - roi.y)};
      }
      const float det =
          (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[2] - p[0]).x() * (p[1] - p[0]).y();
      if (std::abs(det) < 1e-12f) continue;
      const int x0 = std::max(
          0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))) - reach);
      const int x1 =
          std::min(roi.width - 1,
                   static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))) + reach);
      const int y0 = std::max(
          0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))) - reach);
      const int y1 =
          std::min(roi.height - 1,
                   static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))) + reach);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const Eigen::Vector2f q(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
          const Eigen::Vector2f d = q - p[0];
          const float b1 = (d.x() * (p[2] - p[0]).y() - d.y() * (p[2] - p[0]).x()) / det;
          const float b2 = ((p[1] - p[0]).x() * d.y() - (p[1] - p[0]).y() * d.x()) / det;
          const float b0 = 1.0f - b1 - b2;
          Nearest cand;
          cand.face = f;
          if (b0 >= 0 && b1 >= 0 && b2 >= 0) {
            cand.distance = 0;
            cand.b[0] = b0;
            cand.b[1] = b1;
            cand.b[2] = b2;
          } else {
            for (int k = 0; k < 3; ++k) {
              const Eigen::Vector2f e = p[(k + 1) % 3] - p[k];
              const float t =
                  std::clamp((q - p[k]).dot(e) / std::max(e.squaredNorm(), 1e-12f), 0.0f, 1.0f);
              const float dist = (q - (p[k] + t * e)).norm();
              if (dist < cand.distance) {
                cand.distance = dist;
                cand.edge = k;
                cand.t = t;
                cand.b[0] = cand.b[1] = cand.b[2] = 0;
                cand.b[k] = 1 - t;
                cand.b[(k + 1) % 3] = t;
              }
            }
          }
          if (cand.distance > gutter) continue;
          Nearest& best = nearest[static_cast<size_t>(y * roi.width + x)];
          if (cand.distance < best.distance) best = cand;
        }
      }
    }
  }
  for (int y = 0; y < roi.height; ++y) {
    for (int x = 0; x < roi.width; ++x) {
      const Nearest& nb = nearest[static_cast<size_t>(y * roi.width + x)];
      if (nb.face < 0) continue;
      const int id = out.size();
      out.index.at<int>(y, x) = id;
      out.atlas.emplace_back(x + roi.x, y + roi.y);
      out.point.push_back({nb.face, nb.b[1], nb.b[2]});
      out.inside.push_back(nb.edge < 0);
      std::uint8_t fixed = 0;
      Eigen::Vector3f lab = Eigen::Vector3f::Zero();
      if (nb.edge >= 0) {
        const int g = adjacency(nb.face, nb.edge);
        if (g >= 0 && !target_faces[static_cast<size_t>(g)]) {
          // The same edge point seen from the source face, nudged just inside it.
          const int a = mesh.mesh.F(nb.face, nb.edge), b = mesh.mesh.F(nb.face, (nb.edge + 1) % 3);
          float bg[3] = {0, 0, 0};
          for (int k = 0; k < 3; ++k) {
            if (mesh.mesh.F(g, k) == a)
              bg[k] = 0.98f * (1 - nb.t);
            else if (mesh.mesh.F(g, k) == b)
              bg[k] = 0.98f * nb.t;
            else
              bg[k] = 0.02f;
          }
          lab = source.colour({g, bg[1], bg[2]});
          fixed = 1;
        }
      }
      out.fixed.push_back(fixed);
      out.fixed_lab.push_back(lab);
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> poisson_fill(const TargetTexels& texels,
                                          const Eigen::Vector3f& fallback) {
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  int count = 0;
  for (int t = 0; t < texels.size(); ++t)
    if (texels.fixed[t]) {
      mean += texels.fixed_lab[t];
      ++count;
    }
  const Eigen::Vector3f anchor =
      count ? Eigen::Vector3f(mean / static_cast<float>(count)) : fallback;
  return screened_poisson(texels, {}, {}, {}, {}, anchor, {1.0f, 1e-6f});
}

}  // namespace cs
