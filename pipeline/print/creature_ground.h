// The creature's own up and ground (issue #15): the direction in which it stands on the lowest
// ends of its feet, or on its flattest stable underside, found on the model rather than taken
// from the drawing's up (a quadruped drawn from above has its feet tilted in the drawing).
//
// In: the closed creature (drawing frame: pixels, Y up, Z toward the viewer). Out: the up
// direction (unit, drawing frame) and the tipping angle it gives with a shallow flat cut.
// Method: every direction of a cone around the drawing's up is tried (a Fibonacci spiral, then a
// finer one around the best); for each, the vertices within `contact_depth_share` of the
// lowest point touch the plate, and the score is the tipping angle about their convex hull
// (capped at `enough_tipping_deg`) less `upright_weight` per degree away from the drawing's up.
#pragma once

#include "pipeline/core/mesh.h"

#include <Eigen/Core>

namespace cs {

struct CreatureGroundOptions {
  Eigen::Vector3d drawing_up{0, 1, 0};
  double search_cone_deg = 40;              // a creature is not stood on its side or its back
  int directions = 1500;                    // about 1.8 degrees apart over a 40 degree cone
  double contact_depth_share = 1.5 / 80.0;  // the cut that makes the feet flat, of the height
  double enough_tipping_deg = 45;  // beyond this, standing straighter wins over standing firmer
  double upright_weight = 0.1;     // degrees of tipping angle one degree of lean is worth
};

struct CreatureGround {
  Eigen::Vector3d up{0, 1, 0};     // unit, drawing frame
  double tipping_angle_deg = -90;  // with the contact depth's cut; < 0: no stable rest
  double lean_deg = 0;             // angle between `up` and the drawing's up
  int contact_vertices = 0;
};

CreatureGround find_creature_ground(const TriMesh& creature,
                                    const CreatureGroundOptions& options = {});

}  // namespace cs
