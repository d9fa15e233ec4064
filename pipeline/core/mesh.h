// Triangle meshes in the libigl layout: V is #V x 3 positions, F is #F x 3 vertex indices,
// counter-clockwise seen from outside (outward normals).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace cs {

struct TriMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
};

// Unique undirected edges (i < j), #E x 2.
Eigen::MatrixX2i mesh_edges(const Eigen::MatrixX3i& F);

// Vertex adjacency lists (sorted, unique), one per vertex of a mesh with num_vertices vertices.
std::vector<std::vector<int>> vertex_neighbors(const Eigen::MatrixX3i& F, int num_vertices);

// Per-face neighbours across edges (#F x 3: the face across edge (F(f,k), F(f,k+1)), -1 on a
// boundary or a non-manifold edge).
Eigen::MatrixX3i face_adjacency(const Eigen::MatrixX3i& F);

// Area-weighted unit vertex normals (#V x 3) and per-vertex areas (one third of incident faces).
void vertex_normals_and_areas(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                              Eigen::MatrixX3d& normals, Eigen::VectorXd& areas);

// Unit face normals, #F x 3 (zero rows for degenerate faces).
Eigen::MatrixX3d face_normals(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

// The point of the surface nearest the viewer above drawing-frame point (X, Y): the hit of the
// ray from +Z along -Z with the largest Z, or nullopt when the ray misses the mesh.
std::optional<Eigen::Vector3d> front_surface_point(const TriMesh& mesh, const Eigen::Vector2d& xy);

// The depths Z of every crossing of the line through drawing-frame point (X, Y) along Z with the
// surface, nearest the viewer (largest Z) first; crossings closer than 1e-9 (a line through a
// shared edge or vertex) count once.
std::vector<double> surface_depths_along_z(const TriMesh& mesh, const Eigen::Vector2d& xy);

// Triangle areas, #F.
Eigen::VectorXd face_areas(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

// Mean length of the unique edges.
double mean_edge_length(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace cs
