// Disc features (paper section 5.1, Eq. 11): each geodesic disc sampled on an n x m polar grid in
// its GPC, five channels per sample (L*, a*, b*, lambda * luminance gradient), and the
// rotation-invariant disc distance (min over the n rotations, with the best rotation).
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/texture/geodesic_polar_map.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace cs {

// A point on the surface: a face and the barycentric weights of its corners 1 and 2.
struct SurfacePoint {
  int face = -1;  // -1: not on the surface (outside the disc's faces)
  float b1 = 0, b2 = 0;
};

// The atlas in float CIE L*a*b* (L in [0, 100]) with the mesh's uvs: colour of a surface point.
struct SurfaceTexture {
  const TexturedMesh* mesh = nullptr;  // uv, face_uv
  cv::Mat lab;                         // CV_32FC3, same size as mesh->texture
  // Texel coordinates (x right, y down, texel centres at +0.5) of a surface point.
  Eigen::Vector2f texel(const SurfacePoint& p) const;
  Eigen::Vector3f colour(const SurfacePoint& p) const;  // bilinear
};

// Bilinear sample of a CV_32FC3 image at continuous texel coordinates (clamped at the border).
// Inline: features and voting call it per sample.
inline Eigen::Vector3f bilinear_lab(const cv::Mat& lab, float x, float y) {
  x -= 0.5f;
  y -= 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float tx = x - fx, ty = y - fy;
  const int x0 = std::clamp(static_cast<int>(fx), 0, lab.cols - 1),
            x1 = std::min(x0 + 1, lab.cols - 1);
  const int y0 = std::clamp(static_cast<int>(fy), 0, lab.rows - 1),
            y1 = std::min(y0 + 1, lab.rows - 1);
  const float* r0 = lab.ptr<float>(y0);
  const float* r1 = lab.ptr<float>(y1);
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c)
    out[c] = (1 - ty) * ((1 - tx) * r0[3 * x0 + c] + tx * r0[3 * x1 + c]) +
             ty * ((1 - tx) * r1[3 * x0 + c] + tx * r1[3 * x1 + c]);
  return out;
}

// Locates disc-local points (GPC, Cartesian) on the disc's faces through a uniform grid.
class DiscLocator {
 public:
  // reach: only points within this box half-width are ever located (faces wholly outside it are
  // left out of the grid); the default takes the whole disc.
  DiscLocator(const GeodesicDisc& disc, float cell,
              float reach = std::numeric_limits<float>::infinity());
  SurfacePoint locate(const Eigen::Vector2f& x) const;

 private:
  const GeodesicDisc& disc_;
  float cell_, origin_;
  int size_;
  std::vector<int> cell_start_, cell_faces_;  // CSR: faces overlapping each cell
};

struct DiscSampling {
  int angles = 16;               // n
  int radii = 8;                 // m: r_k = radius * k / m, k = 1..m
  float gradient_weight = 0.2f;  // lambda of Eq. 11
};

// Sample points of the disc, index j * m + (k - 1) for angle theta_j = 2 pi j / n (counter-
// clockwise) and radius r_k. Points off the disc's faces have face = -1.
std::vector<SurfacePoint> disc_sample_points(const GeodesicDisc& disc,
                                             const DiscSampling& sampling);

constexpr int kDiscChannels = 5;  // L*, a*, b*, lambda * (radial, tangential) derivative of L*

// Five features per sample (n * m * 5 floats into `out`): L, a, b, and lambda times the radial
// and tangential derivatives of L, per texel of length 1 / texels_per_unit. Layout: one block of
// m * 5 floats per angle j, channel-major inside it (out[(j * 5 + c) * m + (k - 1)]), so that a
// rotation by l * 2 pi / n is a shift by l blocks and a block's distance vectorises. Samples with
// face = -1 get zeros (callers mask them).
void disc_features(const SurfaceTexture& texture, const std::vector<SurfacePoint>& samples,
                   const DiscSampling& sampling, double radius, double texels_per_unit, float* out);

// d(D_s, D_t) = min over l of sum_jk || I_s(theta_j + l dtheta, r_k) - I_t(theta_j, r_k) || over
// the target's valid samples (target_valid: n * m flags, index j * m + k - 1, nullptr = all).
// Stops a rotation once its partial sum is above the best so far or `bound` (returns a value >
// bound when every rotation is). best_rotation receives l.
float disc_distance(const float* source, const float* target, const std::uint8_t* target_valid,
                    const DiscSampling& sampling, float bound, int* best_rotation);

// The same with the target's mask as n * m weights of 0 or 1 (the search's hot path).
float disc_distance_weighted(const float* source, const float* target, const float* target_weight,
                             const DiscSampling& sampling, float bound, int* best_rotation);

// Per radius k and channel, the sum over the n angles of a disc's features (m * 5 floats,
// channel-major). With every target sample valid, sum_k || S_s(k) - S_t(k) || is a lower bound of
// the distance at every rotation (triangle inequality over j), so a candidate whose bound already
// exceeds the current match's distance needs no rotation at all.
void disc_ring_sums(const float* features, const DiscSampling& sampling, float* out);
float disc_distance_lower_bound(const float* source_ring_sums, const float* target_ring_sums,
                                int radii);

}  // namespace cs
