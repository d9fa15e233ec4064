// Paper 4.1: quality constrained Delaunay triangulation of the region inside a part outline.
//
// In: the outline as a simple closed polygon (either orientation) in the drawing frame, pixels.
// Out: a planar triangulation of its interior with nearly equilateral triangles of bounded area
// and angle (CGAL's 2D Delaunay mesher), counter-clockwise faces, and the boundary loop in
// counter-clockwise order. Every boundary vertex lies on the input outline.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cs {

struct TriangulateOutlineOptions {
  int target_triangles = 2000;  // per side of the part; the paper asks for more than 1600
  double min_angle_deg = 28.0;  // Ruppert-style angle bound of the mesher
};

struct OutlineTriangulation {
  Eigen::MatrixX2d V;         // #V x 2, drawing frame (pixels)
  Eigen::MatrixX3i F;         // #F x 3, counter-clockwise
  std::vector<int> boundary;  // boundary loop, counter-clockwise, into V
  double target_edge_length = 0;
  std::string error;  // non-empty when the outline could not be triangulated
  bool ok() const { return error.empty() && F.rows() > 0; }
};

OutlineTriangulation triangulate_outline(const std::vector<Eigen::Vector2d>& outline,
                                         const TriangulateOutlineOptions& options = {});

// Points on the closed polygon at (nearly) uniform arc-length spacing, starting at point 0.
std::vector<Eigen::Vector2d> resample_closed_polygon(const std::vector<Eigen::Vector2d>& polygon,
                                                     double spacing);

}  // namespace cs
