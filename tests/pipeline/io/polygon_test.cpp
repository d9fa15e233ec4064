// Planar polygon predicates used by the annotation loader (pipeline/core/polygon.h).
#include "pipeline/core/polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace cs::polygon {
namespace {

Polygon rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};  // counter-clockwise in a y-up frame
}

Polygon reversed(Polygon p) {
  std::reverse(p.begin(), p.end());
  return p;
}

Polygon circle(Point2 c, double r, int n) {
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    p.emplace_back(c.x() + r * std::cos(t), c.y() + r * std::sin(t));
  }
  return p;
}

TEST(PolygonArea, SignFollowsOrientation) {
  EXPECT_DOUBLE_EQ(signed_area(rect(0, 0, 10, 5)), 50.0);
  EXPECT_DOUBLE_EQ(signed_area(reversed(rect(0, 0, 10, 5))), -50.0);
  EXPECT_DOUBLE_EQ(signed_area(Polygon{{0, 0}, {4, 0}, {0, 3}}), 6.0);
  // Far from the origin the result stays exact.
  EXPECT_DOUBLE_EQ(signed_area(rect(1e6, 1e6, 1e6 + 2, 1e6 + 3)), 6.0);
}

TEST(PolygonArea, DegenerateIsZero) {
  EXPECT_EQ(signed_area({}), 0.0);
  EXPECT_EQ(signed_area(Polygon{{1, 1}, {2, 2}}), 0.0);
  EXPECT_EQ(signed_area(Polygon{{0, 0}, {1, 1}, {2, 2}}), 0.0);
}

TEST(PolygonCentroid, RectangleAndLShape) {
  const Point2 c = centroid(rect(0, 0, 10, 4));
  EXPECT_NEAR(c.x(), 5.0, 1e-12);
  EXPECT_NEAR(c.y(), 2.0, 1e-12);
  // L shape: 2x2 square at the origin plus a 2x1 bar on its right: (2*[1,1] + 1*... ) weighted.
  const Polygon l = {{0, 0}, {4, 0}, {4, 1}, {2, 1}, {2, 2}, {0, 2}};
  // Pieces: [0,4]x[0,1] area 4 centroid (2, 0.5); [0,2]x[1,2] area 2 centroid (1, 1.5).
  const Point2 lc = centroid(reversed(l));
  EXPECT_NEAR(lc.x(), (4 * 2.0 + 2 * 1.0) / 6, 1e-12);
  EXPECT_NEAR(lc.y(), (4 * 0.5 + 2 * 1.5) / 6, 1e-12);
}

TEST(PolygonCentroid, ZeroAreaFallsBackToMean) {
  const Point2 c = centroid(Polygon{{0, 0}, {2, 2}, {4, 4}});
  EXPECT_NEAR(c.x(), 2.0, 1e-12);
  EXPECT_NEAR(c.y(), 2.0, 1e-12);
  EXPECT_TRUE(centroid({}).isZero());
}

TEST(PolygonContains, InsideBoundaryOutsideEitherOrientation) {
  // Concave: a U shape open at the top.
  const Polygon u = {{0, 0}, {30, 0}, {30, 30}, {20, 30}, {20, 10}, {10, 10}, {10, 30}, {0, 30}};
  for (const Polygon& p : {u, reversed(u)}) {
    EXPECT_TRUE(contains(p, {5, 5}));
    EXPECT_TRUE(contains(p, {5, 25}));
    EXPECT_FALSE(contains(p, {15, 20}));  // in the notch
    EXPECT_TRUE(contains(p, {15, 10}));   // on the notch floor (boundary)
    EXPECT_TRUE(contains(p, {0, 0}));     // vertex
    EXPECT_TRUE(contains(p, {30, 12}));   // on an edge
    EXPECT_FALSE(contains(p, {31, 12}));
    EXPECT_FALSE(contains(p, {-0.001, 5}));
  }
}

TEST(PolygonContains, DegenerateInputIsOutside) {
  EXPECT_FALSE(contains({}, {0, 0}));
  EXPECT_FALSE(contains(Polygon{{0, 0}, {1, 0}}, {0.5, 0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(contains(rect(0, 0, 1, 1), {nan, 0.5}));
  EXPECT_FALSE(contains(Polygon{{0, 0}, {nan, 0}, {1, 1}}, {0.5, 0.5}));
}

TEST(PolygonDistance, ToNearestEdgeInsideAndOut) {
  const Polygon r = rect(0, 0, 10, 6);
  EXPECT_NEAR(distance_to_boundary(r, {5, 3}), 3.0, 1e-12);
  EXPECT_NEAR(distance_to_boundary(r, {13, 10}), 5.0, 1e-12);  // to corner (10, 6)
  EXPECT_NEAR(distance_to_boundary(r, {4, 0}), 0.0, 1e-12);
  EXPECT_NEAR(distance_to_boundary(r, {-2, 3}), 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(distance_to_boundary({}, {0, 0})));
}

TEST(PolygonSelfIntersection, SimplePolygonsPass) {
  EXPECT_FALSE(find_self_intersection(rect(0, 0, 10, 10)));
  EXPECT_FALSE(find_self_intersection(reversed(rect(0, 0, 10, 10))));
  EXPECT_FALSE(find_self_intersection(Polygon{{0, 0}, {4, 0}, {0, 3}}));
  const Polygon u = {{0, 0}, {30, 0}, {30, 30}, {20, 30}, {20, 10}, {10, 10}, {10, 30}, {0, 30}};
  EXPECT_FALSE(find_self_intersection(u));
  EXPECT_FALSE(find_self_intersection(circle({500, 400}, 300, 4096)));
}

TEST(PolygonSelfIntersection, FigureEightReportsCrossingEdges) {
  // Edge 0: (0,0)-(10,10) crosses edge 2: (10,0)-(0,10).
  const auto hit = find_self_intersection(Polygon{{0, 0}, {10, 10}, {10, 0}, {0, 10}});
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, std::make_pair(0, 2));
}

TEST(PolygonSelfIntersection, VertexTouchingAnotherEdge) {
  // Point 3 (5, 0) lies on edge 0 (0,0)-(10,0): edges 0 and 2 touch there.
  const auto hit = find_self_intersection(Polygon{{0, 0}, {10, 0}, {10, 10}, {5, 0}, {0, 10}});
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, std::make_pair(0, 2));
}

TEST(PolygonSelfIntersection, RepeatedPointsReportPointIndices) {
  // A bow tie through a shared vertex: points 1 and 4 coincide.
  const auto hit =
      find_self_intersection(Polygon{{0, 0}, {5, 5}, {10, 0}, {10, 10}, {5, 5}, {0, 10}});
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, std::make_pair(1, 4));
  // Consecutive duplicates too.
  const auto dup = find_self_intersection(Polygon{{0, 0}, {10, 0}, {10, 0}, {10, 10}});
  ASSERT_TRUE(dup);
  EXPECT_EQ(*dup, std::make_pair(1, 2));
}

TEST(PolygonSelfIntersection, CollinearFoldsAndOverlaps) {
  // Spike: the outline goes out to (20, 5) and comes back over itself to (15, 5).
  const auto spike =
      find_self_intersection(Polygon{{0, 0}, {10, 0}, {10, 5}, {20, 5}, {15, 5}, {0, 10}});
  ASSERT_TRUE(spike);
  EXPECT_EQ(*spike, std::make_pair(2, 3));
  // Non-adjacent collinear edges overlapping along y = 0.
  const auto overlap = find_self_intersection(
      Polygon{{0, 0}, {10, 0}, {10, 10}, {8, 10}, {8, 0}, {2, 0}, {2, 10}, {0, 10}});
  ASSERT_TRUE(overlap);
  EXPECT_EQ(*overlap, std::make_pair(0, 3));  // edge 3 ends on edge 0, which edge 4 overlaps
}

TEST(PolygonSelfIntersection, PentagramAndDegenerates) {
  Polygon star;
  for (int i = 0; i < 5; ++i) {
    const double t = 2 * std::numbers::pi * (2 * i) / 5;
    star.emplace_back(std::cos(t), std::sin(t));
  }
  EXPECT_TRUE(find_self_intersection(star));
  EXPECT_FALSE(find_self_intersection({}));
  EXPECT_TRUE(find_self_intersection(Polygon{{0, 0}, {1, 0}}));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(find_self_intersection(Polygon{{0, 0}, {inf, 0}, {1, 1}}));
}

TEST(PolygonOverlap, AreaAndCentroidAnyOrientation) {
  const Polygon a = rect(0, 0, 10, 10);
  const Polygon b = rect(5, 2, 20, 6);  // overlap [5,10]x[2,6]: area 20, centre (7.5, 4)
  for (const Polygon& pa : {a, reversed(a)}) {
    for (const Polygon& pb : {b, reversed(b)}) {
      EXPECT_NEAR(overlap_area(pa, pb), 20.0, 1e-9);
      const auto c = overlap_centroid(pa, pb);
      ASSERT_TRUE(c);
      EXPECT_NEAR(c->x(), 7.5, 1e-9);
      EXPECT_NEAR(c->y(), 4.0, 1e-9);
    }
  }
}

TEST(PolygonOverlap, ContainedDisjointTouching) {
  const Polygon big = rect(0, 0, 100, 100);
  const Polygon small = circle({50, 50}, 10, 64);
  EXPECT_NEAR(overlap_area(big, small), std::abs(signed_area(small)), 1e-9);
  EXPECT_EQ(overlap_area(big, rect(200, 0, 300, 100)), 0.0);
  EXPECT_FALSE(overlap_centroid(big, rect(200, 0, 300, 100)));
  EXPECT_NEAR(overlap_area(big, rect(100, 0, 200, 100)), 0.0, 1e-9);  // shared edge only
  // Two separate overlap pieces: a U over a bar.
  const Polygon u = {{0, 0}, {30, 0}, {30, 30}, {20, 30}, {20, 10}, {10, 10}, {10, 30}, {0, 30}};
  const Polygon bar = rect(-5, 20, 35, 25);  // crosses both arms: 2 pieces of 10 x 5
  EXPECT_NEAR(overlap_area(u, bar), 100.0, 1e-9);
  const auto c = overlap_centroid(u, bar);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->x(), 15.0, 1e-9);
  EXPECT_NEAR(c->y(), 22.5, 1e-9);
}

TEST(PolygonOverlap, DegenerateInputNeverThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Polygon good = rect(0, 0, 10, 10);
  const Polygon figure_eight = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  EXPECT_EQ(overlap_area(good, {}), 0.0);
  EXPECT_EQ(overlap_area(good, Polygon{{0, 0}, {nan, 1}, {1, 1}}), 0.0);
  EXPECT_EQ(overlap_area(good, Polygon{{0, 0}, {5, 5}, {10, 10}}), 0.0);
  EXPECT_NO_THROW({
    const double area = overlap_area(good, figure_eight);
    EXPECT_TRUE(std::isfinite(area));
    EXPECT_GE(area, 0.0);
    (void)overlap_centroid(good, figure_eight);
  });
}

// Found by polygon_fuzz: a needle triangle sharing a vertex with a large pentagon. Boost 1.74's
// default rescaling returned the pentagon's whole area (427962 px^2) as the overlap.
TEST(PolygonOverlap, NeedleSharingAVertexStaysWithinTheNeedle) {
  const Polygon needle = {{0, -0.125}, {-0.125, -0.375}, {1458.75, 2912.125}};
  const Polygon pentagon = {
      {0, -0.125}, {-0.125, -288.125}, {130, 0}, {672, -2880}, {31.875, 1638.5}};
  const double needle_area = std::abs(signed_area(needle));
  for (const auto& [p, q] : {std::pair{needle, pentagon}, std::pair{pentagon, needle}}) {
    const double area = overlap_area(p, q);
    EXPECT_GE(area, 0.0);
    EXPECT_LE(area, needle_area * (1 + 1e-9));
  }
}

}  // namespace
}  // namespace cs::polygon
