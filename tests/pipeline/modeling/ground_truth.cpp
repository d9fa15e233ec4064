#include "tests/pipeline/modeling/ground_truth.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace cs::testing {

Spheroid Spheroid::oblique(double tilt_deg, double turn_deg) {
  Spheroid s;
  const double t = tilt_deg * M_PI / 180, p = turn_deg * M_PI / 180;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(p, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.long_axis = turn * Eigen::Vector3d(std::cos(t), 0, std::sin(t));
  s.normal = turn * Eigen::Vector3d(-std::sin(t), 0, std::cos(t));
  return s;
}

Eigen::Vector3d Spheroid::point(double u, double v, double w) const {
  return center + long_semi_axis * u * long_axis + short_semi_axis * v * side_axis() +
         short_semi_axis * w * normal;
}

Eigen::Vector3d Spheroid::surface_normal(double u, double v, double w) const {
  return (u / long_semi_axis * long_axis + v / short_semi_axis * side_axis() +
          w / short_semi_axis * normal)
      .normalized();
}

TriMesh spheroid_mesh(const Spheroid& s, int rings, int segments) {
  TriMesh m;
  const int nv = 2 + (rings - 1) * segments;
  m.V.resize(nv, 3);
  m.V.row(0) = s.point(1, 0, 0).transpose();
  m.V.row(nv - 1) = s.point(-1, 0, 0).transpose();
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * k / segments;
      m.V.row(1 + (r - 1) * segments + k) =
          s.point(std::cos(th), std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph))
              .transpose();
    }
  std::vector<Eigen::Vector3i> f;
  auto idx = [&](int r, int k) { return 1 + (r - 1) * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) f.emplace_back(0, idx(1, k), idx(1, k + 1));
  for (int r = 1; r + 1 < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      f.emplace_back(idx(r, k), idx(r + 1, k), idx(r + 1, k + 1));
      f.emplace_back(idx(r, k), idx(r + 1, k + 1), idx(r, k + 1));
    }
  for (int k = 0; k < segments; ++k)
    f.emplace_back(nv - 1, idx(rings - 1, k + 1), idx(rings - 1, k));
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  // Orient outward.
  double vol = 0;
  for (Eigen::Index i = 0; i < m.F.rows(); ++i)
    vol += Eigen::Vector3d(m.V.row(m.F(i, 0)))
               .dot(Eigen::Vector3d(m.V.row(m.F(i, 1))).cross(Eigen::Vector3d(m.V.row(m.F(i, 2)))));
  if (vol < 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

std::vector<Eigen::Vector2d> spheroid_outline(const Spheroid& s, int points) {
  Eigen::Matrix3d M;
  M << s.long_semi_axis * s.long_axis, s.short_semi_axis * s.side_axis(),
      s.short_semi_axis * s.normal;
  const Eigen::Matrix2d C = M.topRows<2>() * M.topRows<2>().transpose();
  const Eigen::Matrix2d L = C.llt().matrixL();
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < points; ++i) {
    const double t = 2 * M_PI * i / points;
    out.push_back(s.center.head<2>() + L * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return out;
}

std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> spheroid_landmarks(const Spheroid& s,
                                                                            int count) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> out;
  for (const auto& [a, b] : spheroid_landmark_points(s, count))
    out.emplace_back(a.head<2>(), b.head<2>());
  return out;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> spheroid_landmark_points(const Spheroid& s,
                                                                                  int count) {
  // Symmetric pairs (u, v, +w) and (u, v, -w) that are both visible, like a pair of eyes: among
  // pairs whose normals both face the viewer (z >= 0.05), the widest apart, at least 0.5 apart
  // from each other in (u, v).
  std::vector<std::pair<double, Eigen::Vector3d>> candidates;
  for (double u = -0.9; u <= 0.9; u += 0.05)
    for (double v = -0.9; v <= 0.9; v += 0.05) {
      const double w2 = 1 - u * u - v * v;
      if (w2 < 0.0225) continue;
      const double w = std::sqrt(w2);
      const double facing = std::min(s.surface_normal(u, v, w).z(), s.surface_normal(u, v, -w).z());
      if (facing >= 0.05) candidates.push_back({w, Eigen::Vector3d(u, v, w)});
    }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Eigen::Vector3d> chosen;
  for (const auto& [width, uvw] : candidates) {
    if (static_cast<int>(chosen.size()) == count) break;
    bool far = true;
    for (const auto& c : chosen) far = far && (c.head<2>() - uvw.head<2>()).norm() >= 0.5;
    if (far) chosen.push_back(uvw);
  }
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (const auto& c : chosen)
    out.emplace_back(s.point(c.x(), c.y(), c.z()), s.point(c.x(), c.y(), -c.z()));
  return out;
}

std::vector<Eigen::Vector2d> spheroid_midline(const Spheroid& s, int points) {
  // The symmetry curve is theta -> (cos theta, sin theta, 0); its near half is where the surface
  // normal faces the viewer. Find the two end points (normal.z = 0) by bisection.
  auto nz = [&](double th) { return s.surface_normal(std::cos(th), std::sin(th), 0).z(); };
  double start = 0;
  for (int i = 0; i < 720; ++i)
    if (nz(2 * M_PI * i / 720) > nz(start)) start = 2 * M_PI * i / 720;  // most viewer-facing
  auto edge = [&](double dir) {
    double lo = start, hi = start + dir * M_PI;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (nz(mid) > 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  const double a = edge(-1), b = edge(1);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < points; ++i) {
    const double th = a + (b - a) * i / (points - 1);
    out.push_back(s.point(std::cos(th), std::sin(th), 0).head<2>());
  }
  return out;
}

SymmetryOrientation spheroid_orientation(const Spheroid& s) {
  SymmetryOrientation o;
  const Eigen::Vector2d d = s.normal.head<2>();
  o.direction = d.norm() > 1e-12 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(1, 0);
  o.angle_rad = std::acos(std::clamp(s.normal.z(), -1.0, 1.0));
  return o;
}

PartInput spheroid_part_input(const Spheroid& s, bool with_landmarks, bool with_midline) {
  PartInput in;
  in.outline = spheroid_outline(s);
  in.orientation = spheroid_orientation(s);
  in.pivot = s.center;
  if (with_landmarks) in.landmarks = spheroid_landmarks(s, 2);
  if (with_midline) in.midline = spheroid_midline(s);
  return in;
}

double distance_to_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = 1e300;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()], ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace cs::testing
