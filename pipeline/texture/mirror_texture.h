// Paper 4.3 and 5.3: mirroring the better-seen half's texture coordinates onto the other half,
// and the facets left ill-textured.
//
// In: a part mesh (drawing frame), its symmetry plane, the mirror partner of each vertex (#V,
// itself on the seam), per-vertex texture coordinates into the drawing (#V x 2, drawing frame XY,
// pixels) and per-face visibility (texel_visibility). Out: the coordinates with the more visible
// half (larger visible 3D area) copied onto the other half through the vertex pairs.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/plane.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

// Side of each vertex: +1 / -1 for the positive / negative half (signed distance to the plane
// larger / smaller than its partner's), 0 on the seam (its own partner). #V.
std::vector<int> vertex_sides(const TriMesh& mesh, const Plane& plane,
                              const std::vector<int>& mirror);
// Side of each face: the side of its off-seam vertices, 0 when it has none or both. #F.
std::vector<int> face_sides(const Eigen::MatrixX3i& F, const std::vector<int>& vertex_side);

// The mirror image of each face: the face made of the partners of its vertices (any order), or
// -1 where the mesh has none (a mirror map that is not a symmetry of the connectivity). #F.
std::vector<int> mirror_faces(const Eigen::MatrixX3i& F, const std::vector<int>& mirror);

// Ill-textured facets (#F): neither the face nor its mirror image is visible. A face without a
// mirror image is ill-textured when it is not visible.
std::vector<std::uint8_t> ill_textured_faces(const std::vector<std::uint8_t>& visible,
                                             const std::vector<int>& mirror_face);

struct MirrorTexture {
  Eigen::MatrixX2d coords;  // #V x 2, drawing frame XY, pixels
  // +1: the positive half's coordinates were copied onto the negative half; -1 the reverse;
  // 0: nothing was copied (no face is visible).
  int source_side = 0;
  double visible_area_positive = 0;  // 3D area of visible faces per half, pixels^2
  double visible_area_negative = 0;
  std::string error;
  bool ok() const { return error.empty(); }
};

MirrorTexture mirror_texture_coords(const TriMesh& mesh, const Plane& plane,
                                    const std::vector<int>& mirror, const Eigen::MatrixX2d& coords,
                                    const std::vector<std::uint8_t>& visible);

// Empty when `mirror` is a valid partner map for a mesh with num_vertices vertices (right size,
// in range, an involution); else what is wrong.
std::string check_mirror_map(const std::vector<int>& mirror, int num_vertices);

}  // namespace cs
