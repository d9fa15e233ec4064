// Surface texture inpainting (paper section 5.1, Algorithm 1). In: a TexturedMesh whose
// ill_textured faces form the target region T. Out: the same mesh with T given its own charts in
// the atlas (new locally injective parameterisation, texels no coarser than the drawing's around
// them), filled by a Poisson initialisation and then, radius by radius, PatchMatch over geodesic
// discs and disc voting blended by a screened Poisson solve; face_uv updated for T's faces.
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/disc_voting.h"
#include "pipeline/texture/patchmatch_surface.h"
#include "pipeline/texture/target_parameterization.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct InpaintOptions {
  DiscSampling sampling;  // n = 16 angles, m = 8 radii, lambda = 0.2
  // Disc radii in mean edge lengths, from r_max down to r_min by r_step (paper: r_max -> r_min).
  double radius_max_edges = 6.0;
  double radius_min_edges = 2.0;
  double radius_step_edges = 2.0;
  int max_iterations_per_scale = 6;
  double energy_tolerance = 0.01;  // stop a scale when the total energy changes less (relative)
  double falloff_sigma_fraction = 0.5;   // voting's Gaussian sigma as a fraction of the radius
  float poisson_gradient_weight = 1.0f;  // lambda of Eq. 12
  double max_target_fraction = 0.9;      // above this share of the area: Poisson fill only
  bool poisson_only = false;             // the baseline: Poisson fill, no search or voting
  PatchMatchOptions search;
  TargetParameterizationOptions parameterization;
  cv::Rect free_rect;  // atlas texels reserved for the new charts; empty: grow the atlas
  std::uint32_t seed = 1;
  // Worker threads for discs, feature updates and the CPU fallback voter (0: the hardware's
  // count). The result does not depend on it: work is split per disc (or per atlas band).
  int threads = 0;
};

struct InpaintStats {
  double inpainted_fraction = 0;  // share of the surface area filled
  int target_faces = 0, charts = 0, target_texels = 0;
  double texels_per_unit = 0;
  int scales = 0, iterations = 0;
  std::vector<int> target_discs, source_discs;  // per scale
  std::vector<double> energies;                 // total energy after each vote
  double parameterization_s = 0, discs_s = 0, search_s = 0, vote_s = 0, poisson_s = 0;
  std::string voter;  // backend that voted ("cpu", "egl", or empty when no voting happened)
};

struct InpaintResult {
  TexturedMesh mesh;
  InpaintStats stats;
  std::vector<std::string> warnings;
};

// voter: the voting backend (EGL where available); nullptr votes on the CPU with a warning.
// Never throws on bad input: an unusable input comes back unchanged with a warning.
InpaintResult inpaint_surface(const TexturedMesh& input, const InpaintOptions& options,
                              DiscVoter* voter);

// BGR (CV_8UC3) <-> float L*a*b* (CV_32FC3, L in [0, 100]).
cv::Mat bgr_to_lab(const cv::Mat& bgr);
cv::Vec3b lab_to_bgr(const Eigen::Vector3f& lab);

}  // namespace cs
