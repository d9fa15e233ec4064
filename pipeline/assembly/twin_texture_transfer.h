// Paper 5.2: texture transfer between mirror twins (paired limbs, `mirror_of`).
//
// The far twin is partly covered in the drawing, so its own texture coordinates show whatever
// covers it; it takes the near twin's instead. Steps: the symmetry curves (seam loops, projected
// onto the drawing plane) are matched by inner-distance shape contexts and dynamic programming,
// pinned at the junctions; each half of each twin is mapped onto the unit disc (near: boundary by
// arc length; far: boundary moved to the angles of its matched near points), interior by
// mean-value (Floater) weights, injective on the convex circle; every far vertex is located in
// the near disc of the same half and takes the near twin's interpolated drawing coordinates.
//
// Frames: meshes and coordinates in the drawing frame (X = u, Y = H - v, Z toward the viewer,
// pixels). The "front" half of a part is the one whose faces run along its seam loop
// counter-clockwise in XY (it faces the viewer when the seam is the silhouette); front maps to
// front, back to back.
#pragma once

#include "pipeline/assembly/disc_parameterization.h"
#include "pipeline/assembly/inner_distance_shape_context.h"
#include "pipeline/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace cs {

struct PartResult;

struct TwinSide {
  TriMesh mesh;                     // closed, mirror-symmetric, outward CCW, drawing frame
  std::vector<int> mirror;          // #V: mirror partner across the part's plane (self on seam)
  Eigen::MatrixX2d drawing_coords;  // #V x 2: per-vertex texture coordinates, drawing-frame XY px
  Eigen::Vector2d junction = Eigen::Vector2d::Zero();  // drawing frame: outline point near parent
};

// A TwinSide from a modelled part (mesh and mirror map), its per-vertex drawing coordinates and
// its junction point.
TwinSide twin_side(const PartResult& part, const Eigen::MatrixX2d& drawing_coords,
                   const Eigen::Vector2d& junction);

// The two halves of a closed mirror-symmetric mesh and the seam loop between them.
struct MirrorHalves {
  std::vector<int> seam;  // seam vertices in order, counter-clockwise in drawing XY
  // [0] front: faces run along `seam` in its order; [1] back: against it.
  std::array<Eigen::MatrixX3i, 2> faces;
  std::string error;
  bool ok() const { return error.empty(); }
};
MirrorHalves split_mirror_halves(const TriMesh& mesh, const std::vector<int>& mirror);

struct TwinTransferOptions {
  int outline_samples = 100;  // per symmetry curve, for the shape contexts and the matching
  ShapeContextOptions shape_context;
  CyclicMatchOptions matching;
  DiscMapOptions disc;  // weights of both twins' disc maps
  // Optional user key correspondences (near point, far point), drawing frame, besides the junction.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> key_pairs;
};

struct TwinCorrespondence {
  int near_sample = 0, far_sample = 0;    // sample indices, 0 = the junction
  Eigen::Vector2d near_point, far_point;  // drawing frame
};

struct TwinTransfer {
  Eigen::MatrixX2d far_coords;  // #V(far) x 2: the near twin's drawing coordinates, px
  std::vector<TwinCorrespondence> correspondences;  // cyclic order, from the junction pair
  double match_cost = 0;
  // Flipped triangles per half [front, back]: the near twin's disc, the far twin's disc with its
  // boundary by arc length, and after the boundary moved to the correspondences.
  std::array<int, 2> near_flips{0, 0}, far_initial_flips{0, 0}, far_flips{0, 0};
  int far_vertices_outside = 0;  // far interior vertices outside the near disc polygon (snapped)
  std::string error;
  bool ok() const { return error.empty(); }
};

TwinTransfer transfer_twin_texture(const TwinSide& near, const TwinSide& far,
                                   const TwinTransferOptions& options = {});

}  // namespace cs
