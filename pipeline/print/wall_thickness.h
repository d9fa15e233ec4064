// Wall and feature thickness of the printable toy: measure it, and thicken thin regions locally.
//
// In: a closed, outward-oriented triangle mesh (cs::TriMesh) in printer millimetres, any frame.
// Thickness is the shape diameter, CGAL Surface_mesh_segmentation's raw `sdf_values`
// (postprocess = false, so in mesh units): per face, the outlier-trimmed mean length of `rays`
// rays cast from the centroid into the solid, inside a cone around the inward normal, to the
// opposite surface. (Thickening re-measures only the faces a round moved, against the whole
// mesh; sdf_values can only measure a whole mesh, so this calls the class it is built on,
// CGAL::internal::SDF_calculation, with sdf_values' settings: the values are identical.)
//
// Cone angle: within a cone the rays measure a ball of diameter D short (chords D cos a) and a
// plate of thickness t long (t / cos a); a cylinder comes out right. With the segmentation
// default of 120 degrees and 25 rays a 20 mm ball reads 15.7 mm and a 1 mm plate 1.24 mm (it
// would pass FDM's 1.2 mm), so the default here is a 30 degree cone: ball 19.9 mm, plate 1.005
// mm, a 0.8 mm stick 0.796 mm (its normal-ray chord). The rays in so narrow a cone are nearly
// parallel, so few do: 4 rays measure those shapes within 0.2 % of 15 rays, in a quarter of the
// time (a 20,000-vertex, 40,000-face toy, one core of a loaded 2-core EPYC: 0.56 s with 4 rays,
// 0.67 s with 5, 1.9 s with 15).
#pragma once

#include "pipeline/core/mesh.h"

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

namespace cs {

struct WallThicknessOptions {
  int rays = 4;                    // rays per face for the shape diameter (see above)
  double cone_angle = M_PI / 6.0;  // full opening angle of the ray cone, radians (see above)
  double falloff_slope = 0.5;      // the offset changes by at most this many mm per mm of surface
  int falloff_rings = 3;           // smooth falloff of the offset into the neighbouring surface
  int max_rounds = 3;              // measure/thicken rounds
};

// Per-face local thickness in mm (#F). -1 marks a face with no value (degenerate, or no ray hit
// the opposite side: an open or inverted mesh). Empty for an empty or invalid mesh.
Eigen::VectorXd local_thickness_mm(const TriMesh& mesh, const WallThicknessOptions& options = {});

// The robust minimum used for min_before_mm / min_after_mm: the area-weighted quantile of the
// per-face thickness below which lies min(1 % of the surface, 1 mm^2) of surface area. A raw
// minimum is one noisy face (a ray through a crease); a plain 1st percentile would hide a thin
// antenna of 0.2 % of a toy's surface, while 1 mm^2 is about the patch a 0.4 mm nozzle lays as
// one spot of a 1.2 mm wall. Faces without a value (-1) are left out; 0 when none has one.
double robust_min_thickness_mm(const TriMesh& mesh, const Eigen::VectorXd& face_thickness_mm);

struct ThickenResult {
  TriMesh mesh;                                // same F; V moved only where thin
  Eigen::VectorXd face_thickness_before_mm;    // #F, local_thickness_mm of the input
  Eigen::VectorXd face_thickness_after_mm;     // #F, of `mesh` (re-measured where it moved)
  double min_before_mm = 0, min_after_mm = 0;  // robust_min_thickness_mm before and after
  double thickened_area_share = 0;             // share of surface area whose vertices moved
  double max_offset_mm = 0;                    // largest vertex displacement
  std::vector<std::string> warnings;
  std::string error;  // empty on success; on error `mesh` is the input, unchanged
};

// Thickens every region thinner than required. required_mm: #V, the thickness each vertex's
// neighbourhood must reach (the caller passes the printer minimum everywhere and twice that near
// part junctions). Per round: face thickness -> vertex thickness (area-weighted mean of the
// incident faces); where that is below required, the deficit d = 1.01 required - thickness (the
// 1 % absorbs the measurement's scatter), and the vertex moves along its outward normal by d/2
// (both sides of a thin wall move, so the wall grows by the missing thickness and no more). The
// offsets fall off into the surrounding surface at falloff_slope, rounded by falloff_rings Jacobi
// steps: never below a vertex's own d/2, never above the largest d/2, zero beyond. The move is a
// normal flow in sub-steps of at most half the shortest edge it moves. Rounds repeat while thin
// vertices remain (up to max_rounds), re-measuring only the faces near the moved ones; a round
// that lowers the robust minimum thickness is undone. Where nothing is thin, no vertex moves
// (bit-identical). Where an offset folds faces over (> 60 degrees from the input) or makes the
// surface self-intersect (CGAL), the offsets there are halved, up to 4 times, then dropped there
// and two rings around, up to 4 times, and then the round is given up; each with a warning, as
// are vertices left thin. On the convex surface (faces whose vertices all have a positive discrete
// mean curvature: ear apexes, snouts, toes) a face may turn up to 160 degrees, since rounding a
// tip turns the faces beside it; self-intersection still guards it. Offsetting along normals cannot
// grow a concave crease (a stick meeting a ball): the crease is where thin vertices are most likely
// left.
ThickenResult thicken_thin_walls(const TriMesh& mesh, const Eigen::VectorXd& required_mm,
                                 const WallThicknessOptions& options = {});

}  // namespace cs
