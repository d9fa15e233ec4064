#include "pipeline/print/wall_thickness.h"

#include "pipeline/mesh/mesh_checks.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace cs {
namespace {

// Unit icosahedron subdivided `levels` times, projected on a sphere of `radius`.
TriMesh icosphere(double radius, int levels) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0},
                                    {0, -1, p}, {0, 1, p}, {0, -1, -p}, {0, 1, -p},
                                    {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& x : v) x.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<size_t>(a)] + v[static_cast<size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], a, c}, {t[1], b, a}, {t[2], c, b}, {a, b, c}});
    }
    f = std::move(next);
  }
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < v.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = radius * v[i].transpose();
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  return m;
}

double signed_volume(const TriMesh& m) {
  double vol = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    vol +=
        Eigen::Vector3d(m.V.row(m.F(f, 0)))
            .dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2))))) /
        6.0;
  return vol;
}

// A surface of revolution about +X through the profile points (x, radius), from a pole on the
// axis at x_start to a pole at x_end; `segments` vertices per ring. Outward-oriented.
TriMesh revolve(const std::vector<Eigen::Vector2d>& profile, double x_start, double x_end,
                int segments) {
  const int rings = static_cast<int>(profile.size());
  TriMesh m;
  m.V.resize(rings * segments + 2, 3);
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * M_PI * j / segments;
      m.V.row(i * segments + j) << profile[static_cast<size_t>(i)].x(),
          profile[static_cast<size_t>(i)].y() * std::cos(phi),
          profile[static_cast<size_t>(i)].y() * std::sin(phi);
    }
  const int start = rings * segments, end = start + 1;
  m.V.row(start) << x_start, 0, 0;
  m.V.row(end) << x_end, 0, 0;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < segments; ++j) {
    const int k = (j + 1) % segments;
    f.emplace_back(start, k, j);
    f.emplace_back(end, (rings - 1) * segments + j, (rings - 1) * segments + k);
    for (int i = 0; i + 1 < rings; ++i) {
      const int a = i * segments + j, b = i * segments + k, c = a + segments, d = b + segments;
      f.emplace_back(a, b, d);
      f.emplace_back(a, d, c);
    }
  }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  if (signed_volume(m) < 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

constexpr double kBallRadius = 10.0, kArmRadius = 0.4, kArmLength = 15.0;
constexpr int kSegments = 32;

// A 20 mm ball with a stick arm (a capsule 0.8 mm thick, 15 mm long) along +X: one closed
// surface, the arm meeting the ball in a crease. Ring spacing about the local segment length.
TriMesh ball_with_arm() {
  const double seg = 2.0 * M_PI / kSegments;
  const double alpha0 = std::asin(kArmRadius / kBallRadius);  // the ball's ring under the arm
  std::vector<Eigen::Vector2d> profile;
  std::vector<double> alphas;
  for (double a = alpha0; a < M_PI - 0.5 * seg; a += std::max(std::sin(a), 0.05) * seg)
    alphas.push_back(a);
  for (auto it = alphas.rbegin(); it != alphas.rend(); ++it)
    profile.emplace_back(kBallRadius * std::cos(*it), kBallRadius * std::sin(*it));
  const double x0 = profile.back().x(), x1 = kBallRadius + kArmLength;
  const int tube_rings = static_cast<int>(std::ceil((x1 - x0) / (1.5 * kArmRadius * seg)));
  for (int i = 1; i <= tube_rings; ++i)
    profile.emplace_back(x0 + (x1 - x0) * i / tube_rings, kArmRadius);
  const int cap_rings = kSegments / 4;
  for (int i = 1; i < cap_rings; ++i) {
    const double b = 0.5 * M_PI * i / cap_rings;
    profile.emplace_back(x1 + kArmRadius * std::sin(b), kArmRadius * std::cos(b));
  }
  return revolve(profile, -kBallRadius, x1 + kArmRadius, kSegments);
}

// Independent thickness: the distance from face f's centroid along its inward normal to the
// nearest other face (Moller-Trumbore against every face), +infinity when nothing is hit. A ray
// through a shared edge (the tube is symmetric) hits both faces, not neither.
double inward_ray_thickness(const TriMesh& m, Eigen::Index f) {
  constexpr double kEdgeSlack = 1e-9;
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  const Eigen::Vector3d origin = (a + b + c) / 3.0, dir = -(b - a).cross(c - a).normalized();
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index g = 0; g < m.F.rows(); ++g) {
    if (g == f) continue;
    const Eigen::Vector3d p = m.V.row(m.F(g, 0)), e1 = Eigen::Vector3d(m.V.row(m.F(g, 1))) - p,
                          e2 = Eigen::Vector3d(m.V.row(m.F(g, 2))) - p;
    const Eigen::Vector3d h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d s = origin - p;
    const double u = s.dot(h) / det;
    if (u < -kEdgeSlack || u > 1 + kEdgeSlack) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double w = dir.dot(q) / det;
    if (w < -kEdgeSlack || u + w > 1 + kEdgeSlack) continue;
    const double t = e2.dot(q) / det;
    if (t > 1e-9) best = std::min(best, t);
  }
  return best;
}

double centroid_x(const TriMesh& m, Eigen::Index f) {
  return (m.V(m.F(f, 0), 0) + m.V(m.F(f, 1), 0) + m.V(m.F(f, 2), 0)) / 3.0;
}

TEST(WallThickness, BallMeasuresItsDiameter) {
  const TriMesh ball = icosphere(10.0, 4);
  const Eigen::VectorXd t = local_thickness_mm(ball);
  ASSERT_EQ(t.size(), ball.F.rows());
  EXPECT_GT(t.minCoeff(), 0.0);
  EXPECT_NEAR(t.mean(), 20.0, 0.6);
  EXPECT_NEAR(robust_min_thickness_mm(ball, t), 20.0, 0.8);
}

// A 1 mm plate (an ear): a flat disc of radius 10 mm with a rounded rim, as a surface of
// revolution about X, its two faces the profile's runs at x = -0.5 and x = +0.5.
TriMesh plate() {
  std::vector<Eigen::Vector2d> profile;
  for (int i = 1; i <= 40; ++i) profile.emplace_back(-0.5, 9.5 * i / 40);
  for (int i = 1; i < 8; ++i) {
    const double b = M_PI * i / 8;
    profile.emplace_back(-0.5 * std::cos(b), 9.5 + 0.5 * std::sin(b));
  }
  for (int i = 40; i >= 1; --i) profile.emplace_back(0.5, 9.5 * i / 40);
  return revolve(profile, -0.5, 0.5, 64);
}

// Faces of the plate's flat middle (2 to 8 mm from its axis).
std::vector<Eigen::Index> plate_middle(const TriMesh& m) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    double r = 0;
    for (int k = 0; k < 3; ++k) r += m.V.row(m.F(f, k)).tail<2>().norm() / 3.0;
    if (r > 2.0 && r < 8.0) out.push_back(f);
  }
  return out;
}

TEST(WallThickness, ThinPlateMeasuresItsThickness) {
  // A wide cone (CGAL's 120 degree default) reads it as 1.24 mm: it would pass a 1.2 mm rule.
  const TriMesh disc = plate();
  const Eigen::VectorXd t = local_thickness_mm(disc);
  ASSERT_EQ(t.size(), disc.F.rows());
  const std::vector<Eigen::Index> middle = plate_middle(disc);
  ASSERT_GT(middle.size(), 100u);
  for (Eigen::Index f : middle) EXPECT_NEAR(t(f), 1.0, 0.02) << "face " << f;
}

TEST(WallThickness, ThinPlateIsThickenedOnBothSides) {
  const TriMesh in = plate();
  const ThickenResult r = thicken_thin_walls(in, Eigen::VectorXd::Constant(in.V.rows(), 1.2));
  ASSERT_TRUE(r.error.empty()) << r.error;
  const std::vector<Eigen::Index> middle = plate_middle(in);
  for (size_t i = 0; i < middle.size(); i += 10) {
    const double t = inward_ray_thickness(r.mesh, middle[i]);
    EXPECT_GE(t, 1.2) << "face " << middle[i];
    EXPECT_LE(t, 1.2 * 1.01 + 0.02) << "face " << middle[i];
  }
  EXPECT_NEAR(r.mesh.V.col(0).maxCoeff(), 0.6, 0.01);  // each side moved out by half
  EXPECT_NEAR(r.mesh.V.col(0).minCoeff(), -0.6, 0.01);
  EXPECT_EQ(check_mesh(r.mesh).self_intersections, 0);
}

TEST(WallThickness, ThinArmIsThickenedToTheMinimumAndNoMore) {
  const TriMesh in = ball_with_arm();
  std::vector<Eigen::Index> arm;  // every 5th face of the arm, root to tip
  for (Eigen::Index f = 0; f < in.F.rows(); f += 5)
    if (centroid_x(in, f) > kBallRadius) arm.push_back(f);
  ASSERT_GT(arm.size(), 1000u);
  double before = std::numeric_limits<double>::infinity();
  for (Eigen::Index f : arm) before = std::min(before, inward_ray_thickness(in, f));
  ASSERT_LT(before, 0.8);

  const ThickenResult r = thicken_thin_walls(in, Eigen::VectorXd::Constant(in.V.rows(), 1.2));
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.mesh.F, in.F);
  EXPECT_EQ(r.face_thickness_before_mm.size(), in.F.rows());
  EXPECT_NEAR(r.min_before_mm, 0.8, 0.01);
  EXPECT_GE(r.min_after_mm, 1.2);
  EXPECT_GT(r.thickened_area_share, 0.0);
  EXPECT_LT(r.thickened_area_share, 0.1);
  EXPECT_LE(r.max_offset_mm, 0.5 * (1.2 * 1.01 - 0.8) + 0.02);

  // The independent check: the whole arm is at least 1.2 mm thick along its normals now.
  double after_min = std::numeric_limits<double>::infinity(), tube_max = 0;
  for (Eigen::Index f : arm) {
    const double t = inward_ray_thickness(r.mesh, f);
    after_min = std::min(after_min, t);
    const double x = centroid_x(in, f);
    if (x > kBallRadius + 1.0 && x < kBallRadius + kArmLength) tube_max = std::max(tube_max, t);
  }
  EXPECT_GE(after_min, 1.2);
  // It grew by the missing thickness (with the stage's 1 % margin) and no more: across the stick
  // clear of the crease at the ball, and at the tip, which moved out by half of it at most.
  EXPECT_LE(tube_max, 1.2 * 1.01 + 0.02);
  EXPECT_LE(r.mesh.V.col(0).maxCoeff(), in.V.col(0).maxCoeff() + 0.5 * (1.2 * 1.01 - 0.8) + 0.02);

  // The ball away from the arm (more than 2 mm from where it meets the ball) does not move.
  int far = 0;
  for (Eigen::Index v = 0; v < in.V.rows(); ++v) {
    const Eigen::Vector3d p = in.V.row(v);
    if (p.x() < kBallRadius - 0.5 && (p - Eigen::Vector3d(kBallRadius, 0, 0)).norm() > 2.0) {
      ++far;
      EXPECT_EQ(r.mesh.V.row(v), in.V.row(v)) << "vertex " << v;
    }
  }
  EXPECT_GT(far, 500);

  const MeshChecks c = check_mesh(r.mesh);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
}

TEST(WallThickness, ThickMeshIsReturnedUnchanged) {
  const TriMesh ball = icosphere(10.0, 3);
  const ThickenResult r = thicken_thin_walls(ball, Eigen::VectorXd::Constant(ball.V.rows(), 3.0));
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.mesh.V == ball.V);
  EXPECT_EQ(r.mesh.F, ball.F);
  EXPECT_EQ(r.thickened_area_share, 0.0);
  EXPECT_EQ(r.max_offset_mm, 0.0);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.min_before_mm, r.min_after_mm);
  EXPECT_GT(r.min_before_mm, 19.0);
}

TEST(WallThickness, DegenerateInputIsAnError) {
  const TriMesh empty;
  EXPECT_EQ(local_thickness_mm(empty).size(), 0);
  const ThickenResult r = thicken_thin_walls(empty, Eigen::VectorXd());
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(r.mesh.V.rows(), 0);

  const TriMesh ball = icosphere(10.0, 1);
  EXPECT_FALSE(thicken_thin_walls(ball, Eigen::VectorXd::Constant(3, 1.2)).error.empty());
  TriMesh bad = ball;
  bad.F(0, 0) = static_cast<int>(bad.V.rows());
  EXPECT_FALSE(thicken_thin_walls(bad, Eigen::VectorXd::Constant(bad.V.rows(), 1.2)).error.empty());
  TriMesh flipped = ball;  // one face against its neighbours: not an oriented surface
  flipped.F.row(0) = Eigen::RowVector3i(ball.F(0, 0), ball.F(0, 2), ball.F(0, 1));
  const ThickenResult f =
      thicken_thin_walls(flipped, Eigen::VectorXd::Constant(ball.V.rows(), 1.2));
  EXPECT_FALSE(f.error.empty());
  EXPECT_TRUE(f.mesh.V == flipped.V);
  EXPECT_TRUE(thicken_thin_walls(ball, Eigen::VectorXd::Constant(ball.V.rows(), NAN)).error.size() >
              0);
  EXPECT_EQ(local_thickness_mm(bad).size(), 0);
}

}  // namespace
}  // namespace cs
