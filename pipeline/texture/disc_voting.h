// Disc voting (paper section 5.1, Fig. 10): every target disc D(p) pulls the texture of its
// matched source disc D(q) into the target charts. D(q) is rasterised with the source texture in
// its own GPC into an intermediate image with a Gaussian falloff; that image is mapped onto the
// target texels through D(p)'s GPC turned by the best angle alpha (the same as turning D(q)'s
// GPC by -alpha, but the image then depends on D(q) alone and can be shared and kept); colours,
// gradients and weights accumulate and are divided by the weight. The pipeline declares the
// interface; render/ holds the EGL backend, this file the CPU reference (and fallback).
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"
#include "pipeline/texture/geodesic_polar_map.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct VoteDisc {
  const GeodesicDisc* target = nullptr;  // D(p)
  const GeodesicDisc* source = nullptr;  // D(q) = NNF(D(p)), entirely in the source region
  float rotation = 0;  // alpha (radians): target polar angle phi matches source angle phi + alpha
};

struct VotingProblem {
  // uv / face_uv: source faces address the drawing's texels, target faces their new charts.
  const TexturedMesh* mesh = nullptr;
  cv::Mat lab;  // CV_32FC3 atlas (L*a*b*) the source discs read
  const std::vector<std::uint8_t>* target_faces = nullptr;  // #F flags: faces votes land on
  cv::Rect roi;  // atlas texels covered by the target charts
  std::vector<VoteDisc> discs;
  float sigma = 1;            // Gaussian falloff (drawing-frame units) about the disc centre
  float texels_per_unit = 1;  // intermediate-image resolution (the target charts' density)
  // 0: a voter may keep nothing between vote() calls. Non-zero: a promise that every problem
  // with this key has the same mesh, target_faces, roi, sigma and texels_per_unit, that each
  // GeodesicDisc it points to stays alive at its address with the same contents, and that lab
  // keeps its texels wherever a source face's bilinear footprint reaches (only texels of the
  // target charts change); a voter may then reuse what it derived from source discs and target
  // discs (the EGL voter keeps intermediate images and target geometry). Keys are not reused.
  std::uint64_t cache_key = 0;
};

// A fresh non-zero VotingProblem::cache_key (process-wide counter).
std::uint64_t new_voting_cache_key();

// Per texel of the roi: the weighted means of colour and of its forward differences (the
// gradient along +x and +y texels, taken through the same source disc), and the total weight.
// Texels with weight 0 hold zeros.
struct VoteResult {
  cv::Mat colour, grad_x, grad_y;  // CV_32FC3, roi.size()
  cv::Mat weight;                  // CV_32F, roi.size()
};

class DiscVoter {
 public:
  virtual ~DiscVoter() = default;
  virtual std::string name() const = 0;
  // Fills `result` (its buffers are reused across votes); an error (kInvalidInput for an
  // incomplete problem, kRender when the backend fails) leaves it unspecified.
  virtual PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) = 0;
};

// Plain CPU implementation of the same rasterisation; the reference for the GPU backend.
// threads (0: the hardware's count) split the roi into bands of rows, each accumulating its
// texels in disc order: the result is the same for every thread count.
class CpuDiscVoter final : public DiscVoter {
 public:
  explicit CpuDiscVoter(int threads = 0) : threads_(threads) {}
  std::string name() const override { return "cpu"; }
  PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) override;

 private:
  int threads_;
};

}  // namespace cs
