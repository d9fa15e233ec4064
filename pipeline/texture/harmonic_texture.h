// Paper 4.3, Eq. 11: harmonic texture coordinates of one part into its drawing.
//
// In: a part mesh (drawing frame, pixels) and its projection constraints (silhouette, landmark
// and midline vertices with drawing-frame XY targets). Out: per-vertex texture coordinates into
// the drawing, #V x 2, drawing frame XY in pixels (image u = X, v = H - Y). Constrained vertices
// are fixed (Dirichlet) at their targets; every other vertex solves the cotangent-Laplace
// equation, so that texture is not stretched near the silhouette when seen from other views.
// Coordinates start from the orthographic projection (X, Y), which free vertices keep only where
// nothing anchors them.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/modeling/fibermesh_solver.h"

#include <Eigen/Sparse>

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct HarmonicTextureOptions {
  // Obtuse and degenerate triangles make cotangent weights negative or unbounded: each angle's
  // cotangent is clamped to [-max_cotangent, max_cotangent] and each edge weight to at least
  // min_weight_fraction times the mean edge weight, so the system stays positive definite (an
  // M-matrix: the map obeys the maximum principle and cannot fold through a wrong-sign weight).
  double max_cotangent = 1e3;
  double min_weight_fraction = 1e-3;
};

struct HarmonicTextureCoords {
  Eigen::MatrixX2d coords;     // #V x 2, drawing frame XY, pixels
  std::vector<uint8_t> fixed;  // #V: 1 where a constraint fixed the vertex
  // Free vertices in components without any constrained vertex: they keep the projection.
  int unanchored_vertices = 0;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// The symmetric weighted Laplacian the map is harmonic for (#V x #V): off-diagonal -w_ij per
// edge with the clamped cotangent weights above, diagonal the row sums of w.
Eigen::SparseMatrix<double> texture_laplacian(const TriMesh& mesh,
                                              const HarmonicTextureOptions& options = {});

// Constraints naming the same vertex more than once fix it at the mean of their targets.
HarmonicTextureCoords harmonic_texture_coords(const TriMesh& mesh,
                                              const std::vector<ProjectionConstraint>& constraints,
                                              const HarmonicTextureOptions& options = {});

}  // namespace cs
