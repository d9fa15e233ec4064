// Generated parts for texturing tests and benchmarks: a latitude-longitude sphere whose polar
// axis is the symmetry plane's normal, so that the equator is the seam and ring i mirrors ring
// rings - i exactly. It is turned by `angle_deg` about the drawing's X axis: at 0 the symmetry
// plane is the drawing plane (one half faces the viewer), at 90 it contains the view direction.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/plane.h"
#include "pipeline/modeling/fibermesh_solver.h"

#include <vector>

namespace cs::testing {

struct SpherePart {
  TriMesh mesh;  // drawing frame, outward CCW
  Plane plane;
  std::vector<int> mirror;
  // Silhouette constraints: the vertices on the sphere's outline seen along Z (|Z - centre Z|
  // within the band: the equator at 0 deg, the meridian through the poles at 90 deg), at their
  // projection.
  std::vector<ProjectionConstraint> constraints;
  Eigen::Vector3d centre;
  double radius = 0;
};

// rings and segments must be even. silhouette_band (a fraction of the radius) widens the
// constraint set to |Z - centre Z| < band * radius, for angles whose outline misses the vertices.
SpherePart sphere_part(const Eigen::Vector3d& centre, double radius, double angle_deg,
                       int rings = 32, int segments = 64, double silhouette_band = 1e-9);

// Meshes one after the other (vertex indices shifted), in the order given.
TriMesh concatenate(const std::vector<const TriMesh*>& meshes);

}  // namespace cs::testing
