// Paper 5.2, "unify": the boolean union of the positioned parts into one solid, smoothing of the
// junctions, and the texture coordinates of the result.
//
// In: the positioned parts (drawing frame, pixels), each a closed, outward-oriented mesh with
// texture coordinates into the drawing (any 2D frame: they are interpolated, never interpreted),
// per vertex (#V x 2) or per face corner (3F x 2, row 3 f + k for corner k of face f), and
// optional per-face ill-textured flags. Out: one mesh (drawing frame) with per-corner
// coordinates and per-face flags, the part each face came from, and which vertices lie in a
// junction band.
//
// Steps: CGAL corefinement unions in part order, with exact constructions kept across the chain
// (exact point maps, as in CGAL's consecutive-booleans example), so that rounding between unions
// cannot create self-intersections; isotropic remeshing and mean-curvature smoothing of a band
// around the intersection curves; coordinates of every vertex from the closest point on the part
// its faces came from (a face that corefinement cut out of a part's face takes that face's
// coordinates exactly); a harmonic map (clamped cotangent weights) over the bands that stitches
// the coordinates of neighbouring parts so that no seam shows.
#pragma once

#include "pipeline/core/mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct PartSurface {
  std::string name;
  TriMesh mesh;                            // drawing frame, closed, outward
  Eigen::MatrixX2d coords;                 // #V x 2, or 3F x 2 per corner
  std::vector<std::uint8_t> ill_textured;  // #F, or empty (none)
};

struct UnionPartsOptions {
  double band_radius_edges = 2.5;  // junction band: this many mean edge lengths from the curve
  int remesh_iterations = 2;       // isotropic remeshing of the band (0: none)
  int smoothing_iterations = 2;    // mean-curvature-flow steps on the band (0: none)
  double smoothing_time = 1e-3;    // CGAL smooth_shape time step per iteration
};

struct UnionResult {
  TriMesh mesh;                            // drawing frame
  Eigen::MatrixX2d corner_coords;          // 3F x 2, row 3 f + k
  std::vector<std::uint8_t> ill_textured;  // #F
  std::vector<int> face_part;              // #F: index into the input parts
  std::vector<std::uint8_t> junction;      // #V: 1 inside a junction band
  bool smoothed = false;  // false when smoothing was skipped or undone (it would self-intersect)
  double union_ms = 0, smooth_ms = 0, coords_ms = 0;
  std::string error;                        // empty on success
  std::vector<std::string> parts_involved;  // named in `error`
  bool separate_piece = false;              // the error: the part named does not touch the others
  bool ok() const { return error.empty(); }
};

UnionResult union_parts(const std::vector<PartSurface>& parts,
                        const UnionPartsOptions& options = {});

// True when the two closed solids share a point: their surfaces cross or one holds the other.
bool solids_intersect(const TriMesh& a, const TriMesh& b);

}  // namespace cs
