// Whether a solid stands: its centre of mass, the convex support polygon of what touches the
// plate, and the tipping angle (the smallest tilt about a support edge that tips it over).
//
// Frame: any; the plate is the plane z = ground_z with +z up. Units as the mesh (mm for prints).
#pragma once

#include "pipeline/core/mesh.h"

#include <Eigen/Core>

#include <vector>

namespace cs {

struct SolidMass {
  double volume = 0;                                 // signed; > 0 for an outward-oriented solid
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // of the solid (uniform density), not of V
};

// Volume and centre of mass of a closed, outward-oriented mesh (divergence theorem).
SolidMass solid_mass(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

// Counter-clockwise convex hull of 2D points (OpenCV's Sklansky hull); empty for no points.
std::vector<Eigen::Vector2d> convex_hull_2d(const std::vector<Eigen::Vector2d>& points);

// Tipping angle in degrees of a solid with centre of mass `centre` resting on the convex
// support polygon `hull` (CCW, xy) on the plane z = ground_z: min over the hull's edges of
// atan(distance from the centre's projection to the edge / centre height). Negative when the
// projection lies outside the hull (it falls); -90 for fewer than three hull points.
double tipping_angle_deg(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector3d& centre,
                         double ground_z);

// The tipping angle (degrees) of a toy standing on the plate z = 0: its centre of mass over the
// convex hull of the vertices within `contact_tol` of the plate (tipping_angle_deg).
double plate_tipping_angle_deg(const TriMesh& toy, double contact_tol);

}  // namespace cs
