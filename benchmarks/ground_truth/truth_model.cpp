#include "benchmarks/ground_truth/truth_model.h"

#include "pipeline/assembly/union_parts.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace cs::ground_truth {
namespace {

using Vec3 = Eigen::Vector3d;

std::pair<double, double> profile_at(const std::vector<std::pair<double, double>>& p, double s) {
  if (p.size() == 1) return p.front();
  const double x = std::clamp(s, 0.0, 1.0) * static_cast<double>(p.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), p.size() - 2);
  const double f = x - static_cast<double>(i);
  return {(1 - f) * p[i].first + f * p[i + 1].first, (1 - f) * p[i].second + f * p[i + 1].second};
}

// The point at arc-length share s along the polyline, and the tangent there.
std::pair<Vec3, Vec3> along(const std::vector<Vec3>& c, const std::vector<double>& cum, double s) {
  const double target = s * cum.back();
  size_t i = 1;
  while (i + 1 < c.size() && cum[i] < target) ++i;
  const double seg = std::max(cum[i] - cum[i - 1], 1e-12);
  const double f = std::clamp((target - cum[i - 1]) / seg, 0.0, 1.0);
  return {c[i - 1] + f * (c[i] - c[i - 1]), (c[i] - c[i - 1]).normalized()};
}

double signed_volume(const TriMesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3 a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

// A smooth path through control points (Catmull-Rom), n points.
std::vector<Vec3> smooth_path(const std::vector<Vec3>& k, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1) * static_cast<double>(k.size() - 1);
    const int j = std::min(static_cast<int>(t), static_cast<int>(k.size()) - 2);
    const double u = t - j;
    const Vec3 p0 = k[static_cast<size_t>(std::max(j - 1, 0))], p1 = k[static_cast<size_t>(j)],
               p2 = k[static_cast<size_t>(j + 1)],
               p3 = k[static_cast<size_t>(std::min(j + 2, static_cast<int>(k.size()) - 1))];
    out.push_back(0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                         (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u));
  }
  return out;
}

TriMesh mirrored_x(const TriMesh& m) {
  TriMesh out = m;
  out.V.col(0) *= -1;
  out.F.col(1).swap(out.F.col(2));
  return out;
}

// Turns the part about the vertical axis through `pivot` by `deg`.
void turn_about_y(TruthPart& p, const Vec3& pivot, double deg) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(deg * M_PI / 180, Vec3::UnitY()).toRotationMatrix();
  for (Eigen::Index v = 0; v < p.mesh.V.rows(); ++v)
    p.mesh.V.row(v) = (R * (p.mesh.V.row(v).transpose() - pivot) + pivot).transpose();
  for (auto& [a, b] : p.landmarks) {
    a = R * (a - pivot) + pivot;
    b = R * (b - pivot) + pivot;
  }
  const Vec3 n = R * p.plane.normal;
  const Vec3 on = R * (-p.plane.offset * p.plane.normal - pivot) + pivot;
  p.plane.normal = n;
  p.plane.offset = -n.dot(on);
}

TruthPart part(std::string name, TriMesh mesh, int parent) {
  TruthPart p;
  p.name = std::move(name);
  p.mesh = std::move(mesh);
  p.parent = parent;
  p.plane.normal = Vec3::UnitX();
  p.plane.offset = 0;
  return p;
}

}  // namespace

TriMesh swept_tube(const std::vector<Vec3>& centre, const Vec3& across,
                   const std::vector<std::pair<double, double>>& semi_axes, int rings,
                   int segments) {
  std::vector<double> cum{0.0};
  for (size_t i = 1; i < centre.size(); ++i)
    cum.push_back(cum.back() + (centre[i] - centre[i - 1]).norm());
  const double length = cum.back();
  TriMesh m;
  m.V.resize(2 + (rings - 1) * segments, 3);
  m.V.row(0) = centre.front().transpose();
  m.V.row(1) = centre.back().transpose();
  for (int r = 1; r < rings; ++r) {
    const double s = static_cast<double>(r) / rings;
    const auto [c, t] = along(centre, cum, s);
    Vec3 a = across - across.dot(t) * t;
    a = a.norm() > 1e-9 ? a.normalized() : t.unitOrthogonal();
    const Vec3 b = t.cross(a);
    auto [ra, rb] = profile_at(semi_axes, s);
    // Rounded ends: a spherical cap over the last radius of length at each end.
    const double d = std::min(s, 1 - s) * length, cap = std::max(ra, rb);
    if (d < cap) {
      const double f = std::sqrt(std::max(0.0, 1 - std::pow(1 - d / cap, 2)));
      ra *= f;
      rb *= f;
    }
    for (int k = 0; k < segments; ++k) {
      const double phi = 2 * M_PI * k / segments;
      m.V.row(2 + (r - 1) * segments + k) =
          (c + ra * std::cos(phi) * a + rb * std::sin(phi) * b).transpose();
    }
  }
  std::vector<Eigen::Vector3i> faces;
  auto at = [&](int r, int k) { return 2 + (r - 1) * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) {
    faces.emplace_back(0, at(1, k + 1), at(1, k));
    faces.emplace_back(1, at(rings - 1, k), at(rings - 1, k + 1));
    for (int r = 1; r + 1 < rings; ++r) {
      faces.emplace_back(at(r, k), at(r, k + 1), at(r + 1, k + 1));
      faces.emplace_back(at(r, k), at(r + 1, k + 1), at(r + 1, k));
    }
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  if (signed_volume(m) < 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

TruthModel quadruped(const QuadrupedShape& q, bool held_out) {
  TruthModel model;
  model.name = q.name;
  model.held_out = held_out;
  const double L = q.body_length, W = 0.5 * q.body_width, H = 0.5 * q.body_height;
  // Body: a slightly arched barrel, fuller at the chest.
  model.parts.push_back(
      part("body",
           swept_tube(smooth_path({{0, 0.02, -0.55 * L}, {0, 0.05, 0}, {0, 0.03, 0.55 * L}}, 40),
                      Vec3::UnitX(),
                      {{0.8 * W, 0.8 * H}, {W, H}, {1.05 * W, 1.1 * H}, {0.9 * W, H}}, 56, 40),
           -1));
  // Neck and head with a snout, the head's parts turned together.
  const Vec3 neck_base(0, 0.25 * H, 0.42 * L),
      neck_top(0, 0.25 * H + q.neck_length, 0.42 * L + 0.55 * q.neck_length);
  model.parts.push_back(part(
      "neck",
      swept_tube(
          smooth_path({neck_base, 0.5 * (neck_base + neck_top) + Vec3(0, 0, 0.03), neck_top}, 20),
          Vec3::UnitX(), {{0.5 * W, 0.55 * H}, {0.45 * W, 0.45 * H}}, 32, 32),
      0));
  const double hr = q.head_radius;
  const Vec3 head_back = neck_top + Vec3(0, 0.3 * hr, -0.6 * hr);
  const Vec3 head_front = neck_top + Vec3(0, 0.1 * hr, 1.0 * hr + q.snout_length);
  TruthPart head = part(
      "head",
      swept_tube(smooth_path({head_back, neck_top + Vec3(0, 0.35 * hr, 0.4 * hr), head_front}, 24),
                 Vec3::UnitX(),
                 {{hr, 1.05 * hr}, {1.05 * hr, hr}, {0.6 * hr, 0.55 * hr}, {0.42 * hr, 0.38 * hr}},
                 48, 36),
      1);
  head.is_head = true;
  const Vec3 eye(0.62 * hr, neck_top.y() + 0.65 * hr, neck_top.z() + 0.55 * hr);
  head.landmarks.push_back({eye, Vec3(-eye.x(), eye.y(), eye.z())});
  const Vec3 nostril(0.3 * hr, head_front.y() + 0.1 * hr, head_front.z() - 0.25 * hr);
  head.landmarks.push_back({nostril, Vec3(-nostril.x(), nostril.y(), nostril.z())});
  model.parts.push_back(head);
  // Ears: flat blades, thinner than wide, up and out from the top of the head.
  const Vec3 ear_root(0.45 * hr, neck_top.y() + 0.85 * hr, neck_top.z() + 0.05 * hr);
  const TriMesh ear = swept_tube(
      smooth_path(
          {ear_root, ear_root + Vec3(0.35 * q.ear_length, 0.7 * q.ear_length, -0.25 * q.ear_length),
           ear_root + Vec3(0.5 * q.ear_length, q.ear_length, -0.45 * q.ear_length)},
          16),
      Vec3(0, 0, 1),
      {{q.ear_width, q.ear_thickness},
       {1.2 * q.ear_width, q.ear_thickness},
       {0.4 * q.ear_width, 0.7 * q.ear_thickness}},
      24, 20);
  model.parts.push_back(part("ear", ear, 2));
  TruthPart far_ear = part("ear_far", mirrored_x(ear), 2);
  far_ear.far_twin_of = "ear";
  model.parts.push_back(far_ear);
  // Legs: tapered, bent at the knee (front legs forward, hind legs back), hips inside the body.
  auto leg = [&](double z, double bend) {
    const Vec3 hip(0.55 * W, -0.2 * H, z), foot(0.6 * W, -0.2 * H - q.leg_length, z + 0.3 * bend);
    return swept_tube(smooth_path({hip, 0.5 * (hip + foot) + Vec3(0, 0, bend), foot}, 24),
                      Vec3::UnitZ(),
                      {{q.leg_radius, q.leg_radius},
                       {0.8 * q.leg_radius, 0.85 * q.leg_radius},
                       {0.62 * q.leg_radius, 0.65 * q.leg_radius}},
                      40, 24);
  };
  const TriMesh front = leg(0.36 * L, q.knee_bend), hind = leg(-0.38 * L, -q.knee_bend);
  model.parts.push_back(part("leg_front", front, 0));
  TruthPart front_far = part("leg_front_far", mirrored_x(front), 0);
  front_far.far_twin_of = "leg_front";
  model.parts.push_back(front_far);
  model.parts.push_back(part("leg_hind", hind, 0));
  TruthPart hind_far = part("leg_hind_far", mirrored_x(hind), 0);
  hind_far.far_twin_of = "leg_hind";
  model.parts.push_back(hind_far);
  // Tail: a tapering tube curled up and forward over the back.
  std::vector<Vec3> curl;
  const Vec3 root(0, 0.35 * H, -0.5 * L);
  for (int i = 0; i <= 30; ++i) {
    const double t = i / 30.0, a = t * q.tail_curl_deg * M_PI / 180,
                 r = q.tail_radius * (1 - 0.45 * t);
    curl.push_back(root + Vec3(0, r * std::sin(a) + 0.05 * t, -r * (1 - std::cos(a)) - 0.08 * t));
  }
  model.parts.push_back(part(
      "tail",
      swept_tube(curl, Vec3::UnitX(), {{0.035, 0.035}, {0.022, 0.022}, {0.014, 0.014}}, 60, 16),
      0));
  // The head turn: head and ears about the vertical through the top of the neck.
  for (TruthPart& p : model.parts)
    if (p.name == "head" || p.name == "ear" || p.name == "ear_far")
      turn_about_y(p, neck_top, q.head_turn_deg);

  std::vector<PartSurface> surfaces;
  for (const TruthPart& p : model.parts)
    surfaces.push_back({p.name, p.mesh, Eigen::MatrixX2d::Zero(p.mesh.V.rows(), 2), {}});
  UnionPartsOptions exact;
  exact.remesh_iterations = 0;
  exact.smoothing_iterations = 0;
  model.whole = union_parts(surfaces, exact).mesh;
  return model;
}

}  // namespace cs::ground_truth
