// Planar polygon predicates and measures used by annotation validation and assembly.
//
// Polygons are simple closed loops of points (first point not repeated), either orientation,
// in any planar frame (image or drawing coordinates). Built on Boost.Geometry.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <vector>

namespace cs::polygon {

using Point2 = Eigen::Vector2d;
using Polygon = std::vector<Point2>;

// Signed area, positive for counter-clockwise loops in a y-up frame.
double signed_area(const Polygon& poly);

// Area centroid of a simple polygon.
Point2 centroid(const Polygon& poly);

// True when p lies inside or on the boundary.
bool contains(const Polygon& poly, const Point2& p);

// Euclidean distance from p to the nearest point of the boundary.
double distance_to_boundary(const Polygon& poly, const Point2& p);

// First pair of non-adjacent edges (i, j), i < j, edge k joining points k and k+1 (mod n), that
// intersect or touch; also reports repeated points. nullopt when the polygon is simple.
std::optional<std::pair<int, int>> find_self_intersection(const Polygon& poly);

// Area of the intersection of two simple polygons, and the centroid of that intersection
// (nullopt when they do not overlap).
double overlap_area(const Polygon& a, const Polygon& b);
std::optional<Point2> overlap_centroid(const Polygon& a, const Polygon& b);

}  // namespace cs::polygon
