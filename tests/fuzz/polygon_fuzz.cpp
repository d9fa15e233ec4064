// libFuzzer target: the polygon predicates (pipeline/core/polygon.h) on arbitrary loops.
//
// The bytes are read as two polygons of 16-bit coordinates in 1/8 px, so that repeated points,
// collinear runs and touching edges are common. Checked: nothing crashes or trips a sanitizer
// (Boost.Geometry included), every result is finite and in range, reported edge indices are
// valid, and the overlap of two simple polygons is no larger than either of them (up to
// Boost's snapping error).
#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

using cs::polygon::Point2;
using cs::polygon::Polygon;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "polygon_fuzz: %s\n", what);
  std::abort();
}

double coordinate(const std::uint8_t* p) {
  std::int16_t v;
  std::memcpy(&v, p, sizeof v);
  return v / 8.0;
}

bool simple(const Polygon& p) {
  return p.size() >= 3 && !cs::polygon::find_self_intersection(p) &&
         std::abs(cs::polygon::signed_area(p)) > 0;
}

double perimeter(const Polygon& p) {
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += (p[(i + 1) % p.size()] - p[i]).norm();
  return sum;
}

double extent(const Polygon& a, const Polygon& b) {
  double lo = 0, hi = 0;
  for (const Polygon* p : {&a, &b}) {
    for (const Point2& q : *p) {
      lo = std::min({lo, q.x(), q.y()});
      hi = std::max({hi, q.x(), q.y()});
    }
  }
  return hi - lo;
}

void check_one(const Polygon& p) {
  const int n = static_cast<int>(p.size());
  if (const auto hit = cs::polygon::find_self_intersection(p)) {
    if (hit->first < 0 || hit->first >= hit->second || hit->second >= n)
      fail("self-intersection indices out of range");
  }
  if (!std::isfinite(cs::polygon::signed_area(p))) fail("area not finite");
  if (!p.empty() && !cs::polygon::centroid(p).allFinite()) fail("centroid not finite");
  const Point2 probe = p.empty() ? Point2::Zero() : Point2(p[0].x() + 0.25, p[0].y() - 0.125);
  (void)cs::polygon::contains(p, probe);
  if (!p.empty() && !(cs::polygon::distance_to_boundary(p, probe) >= 0))
    fail("negative or NaN distance");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t points = (size - 1) / 4;
  const std::size_t split = std::min<std::size_t>(data[0] % 64, points);
  Polygon a, b;
  for (std::size_t i = 0; i < points; ++i) {
    const Point2 q(coordinate(data + 1 + 4 * i), coordinate(data + 3 + 4 * i));
    (i < split ? a : b).push_back(q);
  }
  check_one(a);
  check_one(b);
  const double area = cs::polygon::overlap_area(a, b);
  if (!std::isfinite(area) || area < 0) fail("overlap area not finite or negative");
  if (const auto c = cs::polygon::overlap_centroid(a, b); c && !c->allFinite())
    fail("overlap centroid not finite");
  if (simple(a) && simple(b)) {
    // Boost.Geometry 1.74 snaps to a grid over the joint bounding box before intersecting, so
    // thin slivers come out a little off; the bound allows for that, not for gross errors.
    const double limit =
        std::min(std::abs(cs::polygon::signed_area(a)), std::abs(cs::polygon::signed_area(b)));
    const double slack = 1e-3 * limit + 1e-6 * extent(a, b) * (perimeter(a) + perimeter(b));
    if (area > limit + slack) fail("overlap larger than a polygon");
  }
  return 0;
}
