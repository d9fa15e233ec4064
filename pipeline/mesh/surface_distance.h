// Symmetric surface distance between two triangle meshes (accuracy against ground truth).
//
// In: two meshes in the same frame. Out: the mean and maximum, over area-uniform samples of each
// surface, of the distance to the other surface (CGAL AABB tree), pooled over both directions.
#pragma once

#include "pipeline/core/mesh.h"

namespace cs {

struct SurfaceDistanceOptions {
  int samples_per_mesh = 20000;
  unsigned seed = 1;
};

struct SurfaceDistance {
  double mean = 0.0;
  double max = 0.0;
};

SurfaceDistance symmetric_surface_distance(const TriMesh& a, const TriMesh& b,
                                           const SurfaceDistanceOptions& options = {});

// Length of the diagonal of the axis-aligned bounding box.
double bounding_box_diagonal(const TriMesh& mesh);

}  // namespace cs
