// Planar polygon predicates and measures on Boost.Geometry (see polygon.h).
//
// Every function here is total: degenerate input (fewer than three points, zero area, repeated
// or non-finite points) gives a defined, finite answer and never an exception, because the
// annotation loader runs them on untrusted files.
#include "pipeline/core/polygon.h"

#include <Eigen/Geometry>

// GCC's flow analysis flags Boost.Geometry's rescaling code (rescale_policy.hpp) as possibly
// using an uninitialised factor after inlining; it is assigned on every path that reads it.
// Boost 1.74 snaps both inputs to an integer grid before overlaying them ("rescaling"), and on
// needle-thin polygons sharing a vertex that gives gross errors (an overlap as large as the
// bigger polygon). Later Boost releases drop the rescaling by default; this is the same switch.
// This is the only translation unit that includes Boost.Geometry, so the setting is uniform.
#define BOOST_GEOMETRY_NO_ROBUSTNESS
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace cs::polygon {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise, closed (Boost defaults)
using BMultiPolygon = bg::model::multi_polygon<BPolygon>;

bool all_finite(const Polygon& poly) {
  return std::all_of(poly.begin(), poly.end(), [](const Point2& p) { return p.allFinite(); });
}

// Twice the signed area of triangle (a, b, c): > 0 when c lies left of a->b (y up).
double orient(const Point2& a, const Point2& b, const Point2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

int sign(double x) { return (x > 0) - (x < 0); }

// For c collinear with a-b: true when c lies on the closed segment a-b.
bool within_box(const Point2& a, const Point2& b, const Point2& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
}

// Closed segments a-b and c-d share at least one point.
bool segments_touch(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const int o1 = sign(orient(a, b, c));
  const int o2 = sign(orient(a, b, d));
  const int o3 = sign(orient(c, d, a));
  const int o4 = sign(orient(c, d, b));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && within_box(a, b, c)) || (o2 == 0 && within_box(a, b, d)) ||
         (o3 == 0 && within_box(c, d, a)) || (o4 == 0 && within_box(c, d, b));
}

double point_segment_distance(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Closed, clockwise Boost polygon (bg::correct fixes closure and orientation).
BPolygon to_boost(const Polygon& poly) {
  BPolygon out;
  out.outer().reserve(poly.size() + 1);
  for (const Point2& p : poly) out.outer().emplace_back(p.x(), p.y());
  bg::correct(out);
  return out;
}

bool boxes_overlap(const Polygon& a, const Polygon& b) {
  Eigen::AlignedBox2d box_a, box_b;
  for (const Point2& p : a) box_a.extend(p);
  for (const Point2& p : b) box_b.extend(p);
  return box_a.intersects(box_b);
}

// The intersection of two polygons as Boost multipolygon; empty on degenerate input or when
// Boost gives up on it (it throws on some invalid inputs).
BMultiPolygon intersection(const Polygon& a, const Polygon& b) {
  BMultiPolygon out;
  if (a.size() < 3 || b.size() < 3 || !all_finite(a) || !all_finite(b)) return out;
  if (!boxes_overlap(a, b)) return out;
  if (signed_area(a) == 0.0 || signed_area(b) == 0.0) return out;
  try {
    bg::intersection(to_boost(a), to_boost(b), out);
    // An overlap can be no larger than either polygon; a result that is has gone wrong inside
    // the overlay, and no answer is better than a wrong one.
    const double limit = std::min(std::abs(signed_area(a)), std::abs(signed_area(b)));
    if (!(bg::area(out) <= limit * (1 + 1e-9))) out.clear();
  } catch (...) {
    out.clear();
  }
  return out;
}

}  // namespace

double signed_area(const Polygon& poly) {
  const size_t n = poly.size();
  if (n < 3) return 0.0;
  // Relative to the first point, for precision far from the origin.
  const Point2 o = poly[0];
  double twice = 0.0;
  for (size_t i = 1; i + 1 < n; ++i) {
    const Point2 a = poly[i] - o;
    const Point2 b = poly[i + 1] - o;
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return std::isfinite(twice) ? 0.5 * twice : 0.0;
}

Point2 centroid(const Polygon& poly) {
  if (poly.empty()) return Point2::Zero();
  const Point2 o = poly[0];
  double twice = 0.0;
  Point2 acc = Point2::Zero();
  for (size_t i = 1; i + 1 < poly.size(); ++i) {
    const Point2 a = poly[i] - o;
    const Point2 b = poly[i + 1] - o;
    const double w = a.x() * b.y() - a.y() * b.x();
    twice += w;
    acc += w * (a + b);  // triangle (o, a, b) centroid times 3, weighted by twice its area
  }
  const Point2 c = o + acc / (3.0 * twice);
  if (std::abs(twice) > 0 && c.allFinite()) return c;
  // Zero area: the mean of the points is the most sensible centre.
  Point2 mean = Point2::Zero();
  for (const Point2& p : poly) mean += p / static_cast<double>(poly.size());
  return mean;
}

bool contains(const Polygon& poly, const Point2& p) {
  if (poly.size() < 3 || !all_finite(poly) || !p.allFinite()) return false;
  try {
    return bg::covered_by(BPoint(p.x(), p.y()), to_boost(poly));
  } catch (...) {
    return false;
  }
}

double distance_to_boundary(const Polygon& poly, const Point2& p) {
  const size_t n = poly.size();
  if (n == 0) return std::numeric_limits<double>::infinity();
  if (n == 1) return (poly[0] - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const double d = point_segment_distance(p, poly[i], poly[(i + 1) % n]);
    if (d < best) best = d;  // NaN never wins
  }
  return best;
}

std::optional<std::pair<int, int>> find_self_intersection(const Polygon& poly) {
  const int n = static_cast<int>(poly.size());
  if (n < 2) return std::nullopt;
  // Nothing can be said about a loop through a non-finite point: report the two edges at it.
  for (int i = 0; i < n; ++i) {
    if (!poly[i].allFinite()) {
      const int prev = (i + n - 1) % n;
      return std::make_pair(std::min(prev, i), std::max(prev, i));
    }
  }
  if (n == 2) return std::make_pair(0, 1);  // the two edges run over each other

  // Repeated points: lexicographically smallest pair of indices of equal points.
  std::optional<std::pair<int, int>> best;
  auto offer = [&best](int i, int j) {
    const std::pair<int, int> cand(std::min(i, j), std::max(i, j));
    if (!best || cand < *best) best = cand;
  };
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto point_less = [&poly](int a, int b) {
    const Point2& p = poly[a];
    const Point2& q = poly[b];
    return p.x() < q.x() || (p.x() == q.x() && (p.y() < q.y() || (p.y() == q.y() && a < b)));
  };
  std::sort(order.begin(), order.end(), point_less);
  for (int k = 0; k + 1 < n; ++k) {
    if (poly[order[k]] == poly[order[k + 1]]) {
      // order[k] is the smallest index of its run of equal points when it starts the run.
      if (k == 0 || poly[order[k - 1]] != poly[order[k]]) offer(order[k], order[k + 1]);
    }
  }
  if (best) return best;

  // Edge k joins points k and k+1. Sweep over edges sorted by their left end; only edges whose
  // x ranges overlap are compared, then their y ranges.
  struct Edge {
    double x0, x1, y0, y1;
  };
  std::vector<Edge> edges(n);
  for (int k = 0; k < n; ++k) {
    const Point2& a = poly[k];
    const Point2& b = poly[(k + 1) % n];
    edges[k] = {std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()),
                std::max(a.y(), b.y())};
  }
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&edges](int a, int b) {
    return edges[a].x0 < edges[b].x0 || (edges[a].x0 == edges[b].x0 && a < b);
  });
  for (int s = 0; s < n; ++s) {
    const int e = order[s];
    for (int t = s + 1; t < n && edges[order[t]].x0 <= edges[e].x1; ++t) {
      const int f = order[t];
      if (edges[f].y0 > edges[e].y1 || edges[e].y0 > edges[f].y1) continue;
      const int i = std::min(e, f);
      const int j = std::max(e, f);
      if (best && std::make_pair(i, j) >= *best) continue;
      if (j == i + 1 || (i == 0 && j == n - 1)) {
        // Adjacent edges share a vertex; they are bad only when they fold back over each other.
        const int shared = (j == i + 1) ? j : 0;
        const Point2& q = poly[shared];
        const Point2& a = poly[(shared + n - 1) % n];
        const Point2& c = poly[(shared + 1) % n];
        if (orient(a, q, c) == 0.0 && (a - q).dot(c - q) > 0) offer(i, j);
      } else if (segments_touch(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])) {
        offer(i, j);
      }
    }
  }
  return best;
}

double overlap_area(const Polygon& a, const Polygon& b) {
  const BMultiPolygon out = intersection(a, b);
  if (out.empty()) return 0.0;
  double area = 0.0;
  try {
    area = bg::area(out);
  } catch (...) {
    return 0.0;
  }
  return std::isfinite(area) && area > 0 ? area : 0.0;
}

std::optional<Point2> overlap_centroid(const Polygon& a, const Polygon& b) {
  const BMultiPolygon out = intersection(a, b);
  double total = 0.0;
  Point2 acc = Point2::Zero();
  try {
    for (const BPolygon& piece : out) {
      const double area = bg::area(piece);
      if (!(area > 0)) continue;
      BPoint c(0.0, 0.0);
      bg::centroid(piece, c);
      total += area;
      acc += area * Point2(c.x(), c.y());
    }
  } catch (...) {
    return std::nullopt;
  }
  if (!(total > 0)) return std::nullopt;
  const Point2 c = acc / total;
  if (!c.allFinite()) return std::nullopt;
  return c;
}

}  // namespace cs::polygon
