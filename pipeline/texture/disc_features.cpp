#include "pipeline/texture/disc_features.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs {

Eigen::Vector2f SurfaceTexture::texel(const SurfacePoint& p) const {
  const auto& uv = mesh->uv;
  const auto corners = mesh->face_uv.row(p.face);
  const float b0 = 1.0f - p.b1 - p.b2;
  const float u = static_cast<float>(b0 * uv(corners(0), 0) + p.b1 * uv(corners(1), 0) +
                                     p.b2 * uv(corners(2), 0));
  const float v = static_cast<float>(b0 * uv(corners(0), 1) + p.b1 * uv(corners(1), 1) +
                                     p.b2 * uv(corners(2), 1));
  return {u * static_cast<float>(lab.cols), (1.0f - v) * static_cast<float>(lab.rows)};
}

Eigen::Vector3f SurfaceTexture::colour(const SurfacePoint& p) const {
  const Eigen::Vector2f t = texel(p);
  return bilinear_lab(lab, t.x(), t.y());
}

DiscLocator::DiscLocator(const GeodesicDisc& disc, float cell, float reach)
    : disc_(disc), cell_(cell) {
  float extent = 0;
  for (const auto& c : disc.coords) extent = std::max(extent, c.cwiseAbs().maxCoeff());
  extent = std::min(extent, reach);
  origin_ = -extent - cell;
  size_ = std::max(1, static_cast<int>(std::ceil(2 * (extent + cell) / cell)));
  std::vector<int> counts(static_cast<size_t>(size_ * size_) + 1, 0);
  const float grid_end = origin_ + static_cast<float>(size_) * cell_;
  // False for faces wholly outside the grid (they contain no point that is ever located).
  auto cell_range = [&](const Eigen::Vector3i& f, int& x0, int& x1, int& y0, int& y1) {
    const Eigen::Vector2f a = disc.coords[f[0]], b = disc.coords[f[1]], c = disc.coords[f[2]];
    if (std::max({a.x(), b.x(), c.x()}) < origin_ || std::min({a.x(), b.x(), c.x()}) > grid_end ||
        std::max({a.y(), b.y(), c.y()}) < origin_ || std::min({a.y(), b.y(), c.y()}) > grid_end)
      return false;
    x0 = std::clamp(static_cast<int>((std::min({a.x(), b.x(), c.x()}) - origin_) / cell_), 0,
                    size_ - 1);
    x1 = std::clamp(static_cast<int>((std::max({a.x(), b.x(), c.x()}) - origin_) / cell_), 0,
                    size_ - 1);
    y0 = std::clamp(static_cast<int>((std::min({a.y(), b.y(), c.y()}) - origin_) / cell_), 0,
                    size_ - 1);
    y1 = std::clamp(static_cast<int>((std::max({a.y(), b.y(), c.y()}) - origin_) / cell_), 0,
                    size_ - 1);
    return true;
  };
  for (const auto& f : disc.faces) {
    int x0, x1, y0, y1;
    if (!cell_range(f, x0, x1, y0, y1)) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) ++counts[static_cast<size_t>(y * size_ + x) + 1];
  }
  for (size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  cell_start_ = counts;
  cell_faces_.assign(static_cast<size_t>(counts.back()), 0);
  for (int i = 0; i < static_cast<int>(disc.faces.size()); ++i) {
    int x0, x1, y0, y1;
    if (!cell_range(disc.faces[i], x0, x1, y0, y1)) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        cell_faces_[static_cast<size_t>(counts[static_cast<size_t>(y * size_ + x)]++)] = i;
  }
}

SurfacePoint DiscLocator::locate(const Eigen::Vector2f& p) const {
  const int x = static_cast<int>((p.x() - origin_) / cell_),
            y = static_cast<int>((p.y() - origin_) / cell_);
  if (x < 0 || y < 0 || x >= size_ || y >= size_) return {};
  const size_t c = static_cast<size_t>(y * size_ + x);
  SurfacePoint best;
  float best_min = -1e-3f;
  for (int i = cell_start_[c]; i < cell_start_[c + 1]; ++i) {
    const auto& f = disc_.faces[static_cast<size_t>(cell_faces_[static_cast<size_t>(i)])];
    const Eigen::Vector2f a = disc_.coords[f[0]], e1 = disc_.coords[f[1]] - a,
                          e2 = disc_.coords[f[2]] - a;
    const float det = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(det) < 1e-20f) continue;
    const Eigen::Vector2f d = p - a;
    const float b1 = (d.x() * e2.y() - d.y() * e2.x()) / det;
    const float b2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
    const float m = std::min({b1, b2, 1.0f - b1 - b2});
    if (m > best_min) {
      best_min = m;
      best = {disc_.face_ids[static_cast<size_t>(cell_faces_[static_cast<size_t>(i)])],
              std::clamp(b1, 0.0f, 1.0f), std::clamp(b2, 0.0f, 1.0f)};
      if (best.b1 + best.b2 > 1.0f) {
        const float s = best.b1 + best.b2;
        best.b1 /= s;
        best.b2 /= s;
      }
      if (m >= 0) break;
    }
  }
  return best;
}

std::vector<SurfacePoint> disc_sample_points(const GeodesicDisc& disc,
                                             const DiscSampling& sampling) {
  const int n = sampling.angles, m = sampling.radii;
  const float cell = static_cast<float>(disc.radius / m);
  const DiscLocator locator(disc, cell, static_cast<float>(disc.radius) + cell);
  std::vector<SurfacePoint> samples(static_cast<size_t>(n * m));
  for (int j = 0; j < n; ++j) {
    const float theta = static_cast<float>(2.0 * M_PI * j / n);
    for (int k = 1; k <= m; ++k) {
      const float r = static_cast<float>(disc.radius * k / m);
      samples[static_cast<size_t>(j * m + k - 1)] =
          locator.locate({r * std::cos(theta), r * std::sin(theta)});
    }
  }
  return samples;
}

void disc_features(const SurfaceTexture& texture, const std::vector<SurfacePoint>& samples,
                   const DiscSampling& sampling, double radius, double texels_per_unit,
                   float* out) {
  const int n = sampling.angles, m = sampling.radii;
  thread_local std::vector<Eigen::Vector3f> lab;
  lab.assign(samples.size(), Eigen::Vector3f::Zero());
  for (size_t i = 0; i < samples.size(); ++i)
    if (samples[i].face >= 0) lab[i] = texture.colour(samples[i]);
  const float dr = static_cast<float>(radius / m);
  const float dtheta = static_cast<float>(2.0 * M_PI / n);
  const float per_texel = static_cast<float>(1.0 / texels_per_unit) * sampling.gradient_weight;
  auto L = [&](int j, int k) { return lab[static_cast<size_t>(((j + n) % n) * m + k)][0]; };
  for (int j = 0; j < n; ++j) {
    float* block = out + static_cast<size_t>(j) * m * kDiscChannels;
    for (int k = 0; k < m; ++k) {
      const size_t i = static_cast<size_t>(j * m + k);
      if (samples[i].face < 0) {
        for (int c = 0; c < kDiscChannels; ++c) block[c * m + k] = 0.0f;
        continue;
      }
      block[0 * m + k] = lab[i][0];
      block[1 * m + k] = lab[i][1];
      block[2 * m + k] = lab[i][2];
      const int k0 = std::max(k - 1, 0), k1 = std::min(k + 1, m - 1);
      const float radial = (L(j, k1) - L(j, k0)) / (dr * static_cast<float>(k1 - k0));
      const float r = dr * static_cast<float>(k + 1);
      const float tangential = (L(j + 1, k) - L(j - 1, k)) / (2.0f * r * dtheta);
      block[3 * m + k] = radial * per_texel;
      block[4 * m + k] = tangential * per_texel;
    }
  }
}

void disc_ring_sums(const float* features, const DiscSampling& sampling, float* out) {
  const int n = sampling.angles, m = sampling.radii;
  std::fill(out, out + m * kDiscChannels, 0.0f);
  for (int j = 0; j < n; ++j) {
    const float* block = features + static_cast<size_t>(j) * m * kDiscChannels;
    for (int i = 0; i < m * kDiscChannels; ++i) out[i] += block[i];
  }
}

float disc_distance_lower_bound(const float* source_ring_sums, const float* target_ring_sums,
                                int radii) {
  float sum = 0;
  for (int k = 0; k < radii; ++k) {
    float d2 = 0;
    for (int c = 0; c < kDiscChannels; ++c) {
      const float d = source_ring_sums[c * radii + k] - target_ring_sums[c * radii + k];
      d2 += d * d;
    }
    sum += std::sqrt(d2);
  }
  return sum;
}

namespace {

// Sum over one angle block (M radii, five channels each, channel-major) of the per-sample
// feature distance, each sample's term times its weight (0 or 1). M fixed lets the compiler keep
// the block in vector registers.
template <int M>
inline float block_distance(const float* s, const float* t, const float* w, int m) {
  const int mm = M > 0 ? M : m;
  float sum = 0;
  float d2[M > 0 ? M : 64];
  for (int k = 0; k < mm; ++k) {
    const float d = s[k] - t[k];
    d2[k] = d * d;
  }
  for (int c = 1; c < kDiscChannels; ++c)
    for (int k = 0; k < mm; ++k) {
      const float d = s[c * mm + k] - t[c * mm + k];
      d2[k] += d * d;
    }
  for (int k = 0; k < mm; ++k) sum += std::sqrt(d2[k]) * w[k];
  return sum;
}

template <int M>
float distance_over_rotations(const float* source, const float* target, const float* weight, int n,
                              int m, float bound, int* best_rotation) {
  const int mm = M > 0 ? M : m;
  const size_t block = static_cast<size_t>(mm) * kDiscChannels;
  float best = std::numeric_limits<float>::infinity();
  int best_l = 0;
  for (int l = 0; l < n; ++l) {
    float sum = 0;
    const float limit = std::min(best, bound);
    for (int j = 0; j < n && sum <= limit; ++j) {
      const int js = j + l < n ? j + l : j + l - n;
      sum += block_distance<M>(source + js * block, target + j * block, weight + j * mm, mm);
    }
    if (sum < best) {
      best = sum;
      best_l = l;
    }
  }
  if (best_rotation) *best_rotation = best_l;
  return best;
}

}  // namespace

float disc_distance_weighted(const float* source, const float* target, const float* target_weight,
                             const DiscSampling& sampling, float bound, int* best_rotation) {
  const int n = sampling.angles, m = sampling.radii;
  if (m == 8)
    return distance_over_rotations<8>(source, target, target_weight, n, m, bound, best_rotation);
  if (m <= 64)
    return distance_over_rotations<0>(source, target, target_weight, n, m, bound, best_rotation);
  // Beyond the scratch size: one sample at a time.
  float best = std::numeric_limits<float>::infinity();
  int best_l = 0;
  const size_t block = static_cast<size_t>(m) * kDiscChannels;
  for (int l = 0; l < n; ++l) {
    float sum = 0;
    for (int j = 0; j < n && sum <= std::min(best, bound); ++j) {
      const float* s = source + static_cast<size_t>((j + l) % n) * block;
      const float* t = target + static_cast<size_t>(j) * block;
      for (int k = 0; k < m; ++k) {
        float d2 = 0;
        for (int c = 0; c < kDiscChannels; ++c) {
          const float d = s[c * m + k] - t[c * m + k];
          d2 += d * d;
        }
        sum += std::sqrt(d2) * target_weight[j * m + k];
      }
    }
    if (sum < best) best = sum, best_l = l;
  }
  if (best_rotation) *best_rotation = best_l;
  return best;
}

float disc_distance(const float* source, const float* target, const std::uint8_t* target_valid,
                    const DiscSampling& sampling, float bound, int* best_rotation) {
  std::vector<float> weight(static_cast<size_t>(sampling.angles * sampling.radii), 1.0f);
  if (target_valid)
    for (size_t i = 0; i < weight.size(); ++i) weight[i] = target_valid[i] ? 1.0f : 0.0f;
  return disc_distance_weighted(source, target, weight.data(), sampling, bound, best_rotation);
}

}  // namespace cs
