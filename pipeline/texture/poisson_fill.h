// Target texels and the Poisson (membrane) initialisation of Algorithm 1: the target charts'
// texels are filled by the harmonic interpolation of the colours on the target's boundary.
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/target_parameterization.h"

#include <opencv2/core.hpp>

#include <vector>

namespace cs {

// The texels of the target charts (centres inside a chart triangle or within `gutter` texels of
// one). Texels just outside an edge the target shares with the source are fixed to the source
// colour across that edge (the Dirichlet boundary of both Poisson solves).
struct TargetTexels {
  cv::Rect roi;                            // atlas rectangle holding every chart
  cv::Mat index;                           // CV_32S over roi: texel id or -1
  std::vector<cv::Point> atlas;            // atlas texel per id
  std::vector<SurfacePoint> point;         // nearest point of the target surface
  std::vector<std::uint8_t> fixed;         // 1: Dirichlet texel
  std::vector<std::uint8_t> inside;        // 1: centre inside a chart triangle (0: gutter)
  std::vector<Eigen::Vector3f> fixed_lab;  // L*a*b* of fixed texels (zero otherwise)
  int size() const { return static_cast<int>(atlas.size()); }
};

// source: the atlas in L*a*b* with param.mesh's uvs (source faces are read for the boundary).
TargetTexels target_texels(const TargetParameterization& param,
                           const std::vector<std::uint8_t>& target_faces,
                           const SurfaceTexture& source, float gutter = 1.5f);

// Membrane fill: L*a*b* per texel id, harmonic inside, fixed texels kept. Charts without fixed
// texels get the mean boundary colour (or `fallback` when there is no boundary at all).
std::vector<Eigen::Vector3f> poisson_fill(const TargetTexels& texels,
                                          const Eigen::Vector3f& fallback);

}  // namespace cs
