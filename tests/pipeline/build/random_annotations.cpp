#include "tests/pipeline/build/random_annotations.h"

#include "pipeline/core/polygon.h"

#include <Eigen/Geometry>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cs::testing {
namespace {

using Outline = std::vector<Point2>;

Point2 rotated(const Point2& p, double angle) {
  return {std::cos(angle) * p.x() - std::sin(angle) * p.y(),
          std::sin(angle) * p.x() + std::cos(angle) * p.y()};
}

// A star-shaped blob: r(t) = R (1 + sum of a few harmonics), deep concavities included.
Outline blob(Choices& c, double radius) {
  const int n = c.integer(12, 96);
  double amplitude[6] = {}, phase[6] = {};
  for (int k = 2; k <= 5; ++k) {
    amplitude[k] = c.uniform(0.0, 0.45 / (k - 1));
    phase[k] = c.uniform(0.0, 2 * M_PI);
  }
  Outline out;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    double r = 1.0;
    for (int k = 2; k <= 5; ++k) r += amplitude[k] * std::cos(k * t + phase[k]);
    r = std::max(r, 0.15);
    out.emplace_back(radius * r * std::cos(t), radius * r * std::sin(t));
  }
  return out;
}

// A thin ellipse: aspect ratio up to 10.
Outline capsule(Choices& c, double radius) {
  const int n = c.integer(16, 64);
  const double minor = radius * c.uniform(0.1, 0.6);
  Outline out;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    out.emplace_back(radius * std::cos(t), minor * std::sin(t));
  }
  return out;
}

// A curled tail: a band along an arc whose radius shrinks (a spiral), up to 300 degrees round.
Outline curl(Choices& c, double radius) {
  const int n = c.integer(10, 48);
  const double span = c.uniform(0.5 * M_PI, 300.0 / 180.0 * M_PI);
  const double shrink = c.uniform(0.0, 0.5);
  const double half_width = radius * c.uniform(0.08, 0.3);
  Outline outer, inner;
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n, t = s * span;
    const double r = radius * (1.0 - shrink * s);
    const double w = half_width * (1.0 - 0.6 * s);  // tapering
    outer.emplace_back((r + w) * std::cos(t), (r + w) * std::sin(t));
    inner.emplace_back((r - w) * std::cos(t), (r - w) * std::sin(t));
  }
  Outline out = outer;
  out.insert(out.end(), inner.rbegin(), inner.rend());
  return out;
}

// A pointed ear or horn: a few corners on a circle, straight edges between them.
Outline pointed(Choices& c, double radius) {
  const int corners = c.integer(3, 5), per_edge = c.integer(1, 6);
  std::vector<double> angles;
  for (int i = 0; i < corners; ++i) angles.push_back(c.uniform(0.0, 2 * M_PI));
  std::sort(angles.begin(), angles.end());
  Outline out;
  for (int i = 0; i < corners; ++i) {
    const Point2 a(radius * std::cos(angles[i]), radius * std::sin(angles[i]));
    const double next = angles[(i + 1) % corners];
    const Point2 b(radius * std::cos(next), radius * std::sin(next));
    for (int k = 0; k < per_edge; ++k)
      out.push_back(a + (b - a) * (static_cast<double>(k) / per_edge));
  }
  return out;
}

// One of the shapes, scaled and turned, centred on `centre`; sloppy traces are jittered.
Outline random_outline(Choices& c, const Point2& centre, double radius) {
  Outline shape;
  switch (c.integer(0, 4)) {
    case 0:
      shape = blob(c, radius);
      break;
    case 1:
      shape = capsule(c, radius);
      break;
    case 2:
      shape = curl(c, radius);
      break;
    case 3:
      shape = pointed(c, radius);
      break;
    default: {
      shape = blob(c, radius);
      const double jitter = c.uniform(0.5, 3.0);
      for (Point2& p : shape) p += Point2(c.uniform(-jitter, jitter), c.uniform(-jitter, jitter));
    }
  }
  const double turn = c.uniform(0.0, 2 * M_PI);
  for (Point2& p : shape) p = centre + rotated(p, turn);
  return shape;
}

// A point inside the outline, at least `margin` from its boundary, or the centroid.
Point2 inside_point(Choices& c, const Outline& o, double margin) {
  Eigen::AlignedBox2d box;
  for (const Point2& p : o) box.extend(p);
  for (int attempt = 0; attempt < 60; ++attempt) {
    const Point2 p(c.uniform(box.min().x(), box.max().x()),
                   c.uniform(box.min().y(), box.max().y()));
    if (polygon::contains(o, p) && polygon::distance_to_boundary(o, p) >= margin) return p;
  }
  return polygon::centroid(o);
}

void add_landmarks(Choices& c, PartAnnotation& part, int pairs) {
  for (int i = 0; i < pairs; ++i) {
    const Point2 a = inside_point(c, part.outline, 1.0), b = inside_point(c, part.outline, 1.0);
    if ((a - b).norm() > 1.0) part.landmarks.push_back({a, b});
  }
}

// A chord between two outline points far apart along the loop, bent a little inwards.
void add_midline(Choices& c, PartAnnotation& part) {
  const int n = static_cast<int>(part.outline.size());
  const int i = c.integer(0, n - 1), j = (i + n / 2 + c.integer(-n / 8, n / 8) + n) % n;
  const Point2 a = part.outline[static_cast<size_t>(i)], b = part.outline[static_cast<size_t>(j)];
  const int inner = c.integer(0, 4);
  const Point2 normal = rotated((b - a).normalized(), M_PI / 2);
  std::vector<Point2> line{a};
  for (int k = 1; k <= inner; ++k) {
    const double s = static_cast<double>(k) / (inner + 1);
    line.push_back(a + s * (b - a) + normal * c.uniform(-0.05, 0.05) * (b - a).norm());
  }
  line.push_back(b);
  part.midline = std::move(line);
}

SymmetryAnnotation random_symmetry(Choices& c) {
  SymmetryAnnotation s;
  const double pick = c.uniform(0.0, 1.0);
  if (pick < 0.35) return s;  // absent: default or inherited
  if (pick < 0.8) {
    s.kind = SymmetryAnnotation::Kind::kExplicit;
    const double a = c.uniform(0.0, 2 * M_PI);
    s.direction = Point2(std::cos(a), std::sin(a));
    const double which = c.uniform(0.0, 1.0);
    s.angle_deg = which < 0.15 ? 0.0 : which < 0.25 ? 90.0 : c.uniform(0.0, 90.0);
    return s;
  }
  s.kind = SymmetryAnnotation::Kind::kAuto;
  return s;
}

double random_thickness(Choices& c) {
  const double pick = c.uniform(0.0, 1.0);
  if (pick < 0.1) return 1.0;
  if (pick < 0.2) return c.uniform(0.05, 0.25);
  if (pick < 0.3) return c.uniform(4.0, 20.0);
  return std::exp(c.uniform(std::log(0.25), std::log(4.0)));
}

// A part's annotations apart from its outline and its place in the tree.
void decorate(Choices& c, PartAnnotation& part, int max_side) {
  part.symmetry = random_symmetry(c);
  const bool is_auto = part.symmetry.kind == SymmetryAnnotation::Kind::kAuto;
  if (is_auto || c.chance(0.3)) add_landmarks(c, part, c.integer(1, 2));
  if (is_auto && part.landmarks.empty()) part.symmetry.kind = SymmetryAnnotation::Kind::kAbsent;
  if (c.chance(0.25)) add_midline(c, part);
  part.thickness = random_thickness(c);
  if (c.chance(0.15)) part.depth_offset = c.uniform(-1.0, 1.0) * max_side * c.uniform(0.02, 1.0);
}

bool loads(const Annotations& a) { return parse_annotations(write_annotations(a)).ok(); }

// A child of `parent`: centred near a point of its outline, out by `reach` of its own radius
// (past 1: the outlines barely overlap or, attached by name, not at all).
PartAnnotation random_child(Choices& c, const Annotations& a, int parent, int index) {
  const PartAnnotation& p = a.parts[static_cast<size_t>(parent)];
  const Point2 centroid = polygon::centroid(p.outline);
  const Point2 rim =
      p.outline[static_cast<size_t>(c.integer(0, static_cast<int>(p.outline.size()) - 1))];
  double parent_radius = 0;
  for (const Point2& q : p.outline) parent_radius = std::max(parent_radius, (q - centroid).norm());
  const double radius = parent_radius * c.uniform(0.15, 0.7);
  const double reach = c.chance(0.1) ? c.uniform(0.9, 1.3) : c.uniform(-0.4, 0.8);
  const Point2 out = (rim - centroid).norm() > 1e-9 ? (rim - centroid).normalized() : Point2(1, 0);
  PartAnnotation part;
  part.name = "p" + std::to_string(index);
  part.outline = random_outline(c, rim + out * reach * radius, radius);
  if (reach > 0.6 || c.chance(0.5)) part.attach_to = p.name;
  return part;
}

// The far twin of `near`: its outline moved a little and traced again.
PartAnnotation twin_of(Choices& c, const PartAnnotation& near, const std::string& parent_name) {
  PartAnnotation twin = near;
  twin.name = near.name + "_far";
  twin.mirror_of = near.name;
  twin.attach_to.reset();
  if (c.chance(0.3)) twin.attach_to = parent_name;
  Eigen::AlignedBox2d box;
  for (const Point2& q : near.outline) box.extend(q);
  const Point2 shift(c.uniform(-0.3, 0.3) * box.sizes().x(),
                     c.uniform(-0.3, 0.3) * box.sizes().y());
  for (Point2& q : twin.outline) q += shift;
  twin.depth_offset = 0;
  return twin;
}

}  // namespace

int Choices::integer(int lo, int hi) {
  if (hi <= lo) return lo;
  return std::min(hi, lo + static_cast<int>(std::floor(uniform(0.0, 1.0) * (hi - lo + 1))));
}

double SeededChoices::uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(engine_);
}

Annotations random_annotations(Choices& c, const RandomAnnotationOptions& o) {
  Annotations a;
  a.width = c.integer(o.min_image, o.max_image);
  a.height = c.integer(o.min_image, o.max_image);
  const int max_side = std::max(a.width, a.height);
  const Point2 centre(0.5 * a.width, 0.5 * a.height);
  for (int attempt = 0; attempt < 4 * o.attempts_per_part && a.parts.empty(); ++attempt) {
    PartAnnotation root;
    root.name = "p0";
    root.outline = random_outline(c, centre, c.uniform(0.12, 0.3) * std::min(a.width, a.height));
    decorate(c, root, max_side);
    a.parts.push_back(root);
    if (!loads(a)) a.parts.clear();
  }
  if (a.parts.empty()) {  // a 40 px square always loads
    PartAnnotation square;
    square.name = "p0";
    for (const Point2& corner : {Point2(-1, -1), Point2(1, -1), Point2(1, 1), Point2(-1, 1)})
      square.outline.push_back(centre + 20 * corner);
    a.parts.push_back(square);
  }
  const int parts = c.integer(o.min_parts, o.max_parts);
  for (int index = 1; static_cast<int>(a.parts.size()) < parts && index < 4 * parts; ++index) {
    for (int attempt = 0; attempt < o.attempts_per_part; ++attempt) {
      const int parent = c.integer(0, static_cast<int>(a.parts.size()) - 1);
      PartAnnotation part = random_child(c, a, parent, index);
      decorate(c, part, max_side);
      a.parts.push_back(part);
      if (!loads(a)) {
        a.parts.pop_back();
        continue;
      }
      if (static_cast<int>(a.parts.size()) < parts && c.chance(0.3)) {
        a.parts.push_back(twin_of(c, part, a.parts[static_cast<size_t>(parent)].name));
        if (!loads(a)) a.parts.pop_back();
      }
      break;
    }
  }
  // The loader resolves parent and twin indices.
  return *parse_annotations(write_annotations(a)).annotations;
}

cv::Mat random_drawing(const Annotations& a, Choices& c) {
  cv::Mat drawing(a.height, a.width, CV_8UC3, cv::Scalar(250, 250, 250));
  for (const PartAnnotation& p : a.parts) {
    std::vector<cv::Point> poly;
    for (const Point2& q : p.outline)
      poly.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    const cv::Scalar colour(c.integer(30, 255), c.integer(30, 255), c.integer(30, 255));
    cv::fillPoly(drawing, std::vector<std::vector<cv::Point>>{poly}, colour, cv::LINE_AA);
    cv::polylines(drawing, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(20, 20, 20),
                  2, cv::LINE_AA);
  }
  return drawing;
}

}  // namespace cs::testing
