#include "pipeline/texture/screened_poisson.h"

#include <Eigen/SparseCholesky>

namespace cs {

std::vector<Eigen::Vector3f> screened_poisson(const TargetTexels& texels,
                                              const std::vector<float>& data_weight,
                                              const std::vector<Eigen::Vector3f>& colour,
                                              const std::vector<Eigen::Vector3f>& grad_x,
                                              const std::vector<Eigen::Vector3f>& grad_y,
                                              const Eigen::Vector3f& anchor,
                                              const ScreenedPoissonOptions& options) {
  const int n = texels.size();
  std::vector<int> unknown(static_cast<size_t>(n), -1);
  int num_unknown = 0;
  for (int t = 0; t < n; ++t)
    if (!texels.fixed[t]) unknown[t] = num_unknown++;
  std::vector<Eigen::Vector3f> out(static_cast<size_t>(n));
  for (int t = 0; t < n; ++t) out[t] = texels.fixed[t] ? texels.fixed_lab[t] : anchor;
  if (num_unknown == 0) return out;

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(num_unknown) * 5);
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(num_unknown, 3);
  const double lambda = options.gradient_weight;
  for (int t = 0; t < n; ++t) {
    if (unknown[t] < 0) continue;
    const double w = (data_weight.empty() ? 0.0 : data_weight[t]) + options.regularisation;
    triplets.emplace_back(unknown[t], unknown[t], w);
    const double dw = data_weight.empty() ? 0.0 : data_weight[t];
    rhs.row(unknown[t]) += options.regularisation * anchor.cast<double>().transpose();
    if (dw > 0) rhs.row(unknown[t]) += dw * colour[t].cast<double>().transpose();
  }
  const cv::Point steps[2] = {{1, 0}, {0, 1}};
  for (int a = 0; a < n; ++a) {
    for (int s = 0; s < 2; ++s) {
      const cv::Point pb = texels.atlas[a] + steps[s] - texels.roi.tl();
      if (pb.x >= texels.roi.width || pb.y >= texels.roi.height) continue;
      const int b = texels.index.at<int>(pb);
      if (b < 0) continue;
      const int ua = unknown[a], ub = unknown[b];
      if (ua < 0 && ub < 0) continue;
      const auto& grads = s == 0 ? grad_x : grad_y;
      // Use the gradient where a vote exists at a (its forward difference); elsewhere flat.
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      if (!grads.empty() && !data_weight.empty() && data_weight[a] > 0) g = grads[a].cast<double>();
      if (ua >= 0 && ub >= 0) {
        triplets.emplace_back(ua, ua, lambda);
        triplets.emplace_back(ub, ub, lambda);
        triplets.emplace_back(ua, ub, -lambda);
        triplets.emplace_back(ub, ua, -lambda);
        rhs.row(ua) -= lambda * g.transpose();
        rhs.row(ub) += lambda * g.transpose();
      } else if (ua >= 0) {
        triplets.emplace_back(ua, ua, lambda);
        rhs.row(ua) += lambda * (texels.fixed_lab[b].cast<double>() - g).transpose();
      } else {
        triplets.emplace_back(ub, ub, lambda);
        rhs.row(ub) += lambda * (texels.fixed_lab[a].cast<double>() + g).transpose();
      }
    }
  }
  Eigen::SparseMatrix<double> A(num_unknown, num_unknown);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) return out;
  const Eigen::MatrixX3d x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return out;
  for (int t = 0; t < n; ++t)
    if (unknown[t] >= 0) out[t] = x.row(unknown[t]).transpose().cast<float>();
  return out;
}

}  // namespace cs
