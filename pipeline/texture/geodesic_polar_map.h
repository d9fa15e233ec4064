// Geodesic polar maps (paper section 5.1; Melvaer and Reimers 2012): local geodesic-preserving
// 2D coordinates around a vertex, here by the discrete exponential map (Schmidt et al. 2006):
// Dijkstra ordered by the map's own distance estimate |U|, the tangent frame transported along
// the shortest-path tree.
#pragma once

#include "pipeline/core/mesh.h"

#include <Eigen/Core>

#include <vector>

namespace cs {

// Mesh connectivity reused by every disc: vertex neighbours, incident faces, normals.
struct SurfaceTopology {
  std::vector<std::vector<int>> vertex_neighbors;
  std::vector<std::vector<int>> vertex_faces;
  Eigen::MatrixX3d normals;  // unit vertex normals
  Eigen::VectorXd vertex_areas;
  double mean_edge = 0;
};
SurfaceTopology surface_topology(const TriMesh& mesh);

// A geodesic disc D(v): the vertices within `radius` of the centre and the faces among them.
struct GeodesicDisc {
  int center = -1;
  double radius = 0;
  std::vector<int> vertices;            // mesh vertex ids; vertices[0] == center
  std::vector<Eigen::Vector2f> coords;  // GPC in Cartesian form (x, y), drawing-frame units
  std::vector<Eigen::Vector3i> faces;   // local vertex indices, mesh orientation kept
  std::vector<int> face_ids;            // mesh face id per entry of `faces`
};

// The disc around `center` with local coordinates out to `radius` (vertices up to
// radius + 1.5 edges are kept so that faces crossing the rim
// are whole). The tangent frame's first axis is the projection of the first neighbour's edge: an
// arbitrary but fixed choice, which the rotation-invariant distance makes irrelevant.
GeodesicDisc geodesic_polar_map(const TriMesh& mesh, const SurfaceTopology& topology, int center,
                                double radius);

}  // namespace cs
