// Paper 4.2.2, Eq. 10: a pair of symmetric landmarks (eyes, nostrils) as constraints.
//
// In: the current part mesh (drawing frame) with its mirror map, the symmetry plane, and the two
// landmark points in the drawing frame (X, Y).
// Out: the nearest pair of symmetric, viewer-facing vertices, and their 3D positions solving
// Eq. 10: exactly mirror images about the plane whose projections best fit the two landmarks
// (least squares; a small pull towards the current position fixes the depth that a side view
// leaves undetermined).
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/plane.h"

#include <vector>

namespace cs {

struct SymmetricLandmarkOptions {
  double depth_regularization = 1e-2;  // weight of |x - x_current|^2 against the projection terms
};

struct SymmetricLandmarkSolution {
  int vertex_first = -1;   // matched to the first landmark
  int vertex_second = -1;  // its mirror partner, matched to the second
  Eigen::Vector3d position_first = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_second = Eigen::Vector3d::Zero();
  bool ok() const { return vertex_first >= 0; }
};

// Finds the vertex pair and solves Eq. 10.
SymmetricLandmarkSolution solve_symmetric_landmarks(const TriMesh& mesh,
                                                    const std::vector<int>& mirror,
                                                    const Plane& plane,
                                                    const Eigen::Vector2d& first,
                                                    const Eigen::Vector2d& second,
                                                    const SymmetricLandmarkOptions& options = {});

// Solves Eq. 10 for a given vertex pair (used while a landmark is dragged).
SymmetricLandmarkSolution solve_symmetric_landmarks_for_pair(
    const TriMesh& mesh, const Plane& plane, int vertex_first, int vertex_second,
    const Eigen::Vector2d& first, const Eigen::Vector2d& second,
    const SymmetricLandmarkOptions& options = {});

}  // namespace cs
