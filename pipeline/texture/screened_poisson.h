// Screened Poisson blend (paper Eq. 12): the new target colours minimise
//   sum_t w_t |I_t - C_t|^2 + lambda sum_edges |I_b - I_a - G_ab|^2
// over the target texels' 4-neighbour grid, with the fixed (boundary) texels as Dirichlet data.
// w = 0 and G = 0 give the membrane (Laplace) fill.
#pragma once

#include "pipeline/texture/poisson_fill.h"

#include <vector>

namespace cs {

struct ScreenedPoissonOptions {
  float gradient_weight = 1.0f;  // lambda of Eq. 12
  float regularisation = 1e-6f;  // pull toward `anchor`: keeps charts without boundary solvable
};

// colour, grad_x, grad_y: per texel id (grad_x[t] = wanted I(t + x) - I(t), likewise +y; empty =
// zero); data_weight: per texel id (empty = zero). Returns L*a*b* per texel id.
std::vector<Eigen::Vector3f> screened_poisson(const TargetTexels& texels,
                                              const std::vector<float>& data_weight,
                                              const std::vector<Eigen::Vector3f>& colour,
                                              const std::vector<Eigen::Vector3f>& grad_x,
                                              const std::vector<Eigen::Vector3f>& grad_y,
                                              const Eigen::Vector3f& anchor,
                                              const ScreenedPoissonOptions& options = {});

}  // namespace cs
