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
// Vertices are in order of their geodesic distance estimate, so the disc of a smaller radius about
// the same centre is a prefix of this one (truncate_disc).
struct GeodesicDisc {
  int center = -1;
  double radius = 0;
  std::vector<int> vertices;            // mesh vertex ids; vertices[0] == center
  std::vector<Eigen::Vector2f> coords;  // GPC in Cartesian form (x, y), drawing-frame units
  std::vector<float> distances;         // the map's distance estimate per vertex, nondecreasing
  std::vector<Eigen::Vector3i> faces;   // local vertex indices, mesh orientation kept
  std::vector<int> face_ids;            // mesh face id per entry of `faces`
};

// The disc around `center` with local coordinates out to `radius` (vertices up to
// radius + 1.5 edges are kept so that faces crossing the rim
// are whole). The tangent frame's first axis is the projection of the first neighbour's edge: an
// arbitrary but fixed choice, which the rotation-invariant distance makes irrelevant.
// with_faces = false leaves `faces` and `face_ids` empty (a disc kept only to be truncated).
GeodesicDisc geodesic_polar_map(const TriMesh& mesh, const SurfaceTopology& topology, int center,
                                double radius, bool with_faces = true);

// The disc of `radius` (<= disc.radius) about the same centre, faces included: the vertices up to
// radius + 1.5 edges are a prefix of `disc`'s, with the same coordinates, since the map of a
// vertex depends only on vertices nearer the centre. Equal to geodesic_polar_map(..., radius) up to
// the order of its faces. One exponential map at r_max thus serves every scale.
GeodesicDisc truncate_disc(const GeodesicDisc& disc, const TriMesh& mesh,
                           const SurfaceTopology& topology, double radius);

}  // namespace cs
