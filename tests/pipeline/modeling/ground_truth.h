// Generated ground truth for modelling tests: a spheroid (a smooth round body with circular
// cross-sections) in an oblique pose, and the annotations a careful user would draw for it.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/modeling/model_part.h"

#include <utility>
#include <vector>

namespace cs::testing {

struct Spheroid {
  Eigen::Vector3d center{300, 250, 0};
  double long_semi_axis = 150;  // A, along long_axis
  double short_semi_axis = 75;  // B, the circular cross-section radius
  Eigen::Vector3d long_axis{1, 0, 0};
  Eigen::Vector3d normal{0, 0, 1};  // symmetry plane normal, perpendicular to long_axis, z >= 0

  // Long axis tilted toward the viewer by `tilt_deg`, turned in the drawing by `turn_deg`; the
  // symmetry plane contains the long axis and is tilted by the same angle.
  static Spheroid oblique(double tilt_deg, double turn_deg);
  Eigen::Vector3d side_axis() const { return normal.cross(long_axis); }
  Eigen::Vector3d point(double u, double v, double w) const;  // (u, v, w) on the unit sphere
  Eigen::Vector3d surface_normal(double u, double v, double w) const;
};

TriMesh spheroid_mesh(const Spheroid& s, int rings = 96, int segments = 192);
// Orthographic silhouette (drawing frame), counter-clockwise.
std::vector<Eigen::Vector2d> spheroid_outline(const Spheroid& s, int points = 240);
// Projections of `count` symmetric point pairs that are both visible (surface normal facing the
// viewer), like a pair of eyes.
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> spheroid_landmarks(const Spheroid& s,
                                                                            int count);
// The same pairs in 3D (drawing frame): (u, v, +w) and (u, v, -w).
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> spheroid_landmark_points(const Spheroid& s,
                                                                                  int count);
// Projection of the near (viewer-facing) half of the symmetry curve, end points on the outline.
std::vector<Eigen::Vector2d> spheroid_midline(const Spheroid& s, int points = 24);
SymmetryOrientation spheroid_orientation(const Spheroid& s);
PartInput spheroid_part_input(const Spheroid& s, bool with_landmarks, bool with_midline);

// Distance from p to a closed polygon's boundary.
double distance_to_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace cs::testing
