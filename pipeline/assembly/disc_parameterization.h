// Paper 5.2 (texture transfer): a half of a part (a topological disc bounded by the symmetry
// curve) mapped onto the unit disc, with its boundary on the circle at given angles.
//
// In: vertex positions (#V x 3, any frame; the pipeline passes the drawing frame), the faces of
// the disc (#F x 3 into V, consistently oriented), its boundary loop in the direction the faces
// traverse it, and one angle per boundary vertex, strictly increasing over less than a turn.
// Out: uv (#V x 2, rows of vertices outside the disc are 0) in the unit disc, the boundary on the
// circle, the interior from the linear "harmonic" system sum_j w_ij (u_i - u_j) = 0.
//
// With positive weights (mean-value, uniform) and a convex boundary, this is Tutte/Floater's
// embedding: provably injective, no flipped triangle. Cotangent weights give the discrete
// harmonic map proper, which can flip triangles where angles exceed 90 degrees; flips are counted.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseLU>

#include <memory>
#include <string>
#include <vector>

namespace cs {

enum class DiscWeights {
  kMeanValue,  // Floater 2003: (tan(a/2) + tan(b/2)) / |x_i - x_j|, positive, not symmetric
  kCotangent,  // (cot a + cot b) / 2, the discrete harmonic map; may be negative
  kUniform,    // 1 (Tutte 1963)
};

struct DiscMapOptions {
  DiscWeights weights = DiscWeights::kMeanValue;
};

struct DiscMap {
  Eigen::MatrixX2d uv;        // #V x 2
  int flipped_triangles = 0;  // signed area <= 0 in uv
  std::string error;
  bool ok() const { return error.empty(); }
};

// Angles 2 pi s / L of the boundary vertices, s the arc length from boundary[0], L the length.
std::vector<double> arc_length_angles(const Eigen::MatrixX3d& V, const std::vector<int>& boundary);

// Triangles whose signed area in uv is not positive.
int count_flipped_triangles(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F);

// Factorises the system once; map() places the interior for any boundary angles.
class DiscParameterization {
 public:
  DiscParameterization(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                       const std::vector<int>& boundary, const DiscMapOptions& options = {});
  ~DiscParameterization();

  DiscMap map(const std::vector<double>& boundary_angles) const;
  const std::string& error() const { return error_; }

 private:
  Eigen::MatrixX3i F_;
  std::vector<int> boundary_;
  std::vector<int> interior_;  // global indices of the unknowns
  std::vector<int> local_;     // #V: index into interior_, or -1
  Eigen::Index num_vertices_ = 0;
  // Weights from interior vertices to boundary vertices (for the right-hand side).
  std::vector<std::vector<std::pair<int, double>>> to_boundary_;  // per interior: (k, w)
  std::unique_ptr<Eigen::SparseLU<Eigen::SparseMatrix<double>>> solver_;
  std::string error_;
};

}  // namespace cs
