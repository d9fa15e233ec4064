#include "pipeline/print/stability.h"

#include "pipeline/core/polygon.h"

#include <Eigen/Geometry>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs {

SolidMass solid_mass(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  SolidMass m;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double v6 = a.dot(b.cross(c));  // six times the signed tetrahedron volume
    m.volume += v6 / 6.0;
    moment += v6 / 24.0 * (a + b + c);
  }
  if (std::abs(m.volume) > 0) m.centre = moment / m.volume;
  return m;
}

std::vector<Eigen::Vector2d> convex_hull_2d(const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) return {};
  std::vector<cv::Point2f> in;  // OpenCV's hull takes float or int points
  in.reserve(points.size());
  for (const auto& p : points)
    in.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  std::vector<int> hull;
  cv::convexHull(in, hull, /*clockwise=*/false, /*returnPoints=*/false);
  std::vector<Eigen::Vector2d> out;
  out.reserve(hull.size());
  for (int i : hull) out.push_back(points[static_cast<size_t>(i)]);
  // OpenCV's orientation flag is for image coordinates (y down): make it CCW with y up.
  if (polygon::signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

double tipping_angle_deg(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector3d& centre,
                         double ground_z) {
  if (hull.size() < 3) return -90.0;
  const Eigen::Vector2d c = centre.head<2>();
  const double height = std::max(centre.z() - ground_z, 1e-12);
  double min_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d p = hull[i], q = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d e = q - p;
    if (e.norm() == 0) continue;
    // Signed distance, positive on the inner (left) side of a CCW edge.
    const double d = (e.x() * (c.y() - p.y()) - e.y() * (c.x() - p.x())) / e.norm();
    min_distance = std::min(min_distance, d);
  }
  if (!std::isfinite(min_distance)) return -90.0;
  return std::atan2(min_distance, height) * 180.0 / M_PI;
}

double plate_tipping_angle_deg(const TriMesh& toy, double contact_tol) {
  std::vector<Eigen::Vector2d> touching;
  for (Eigen::Index v = 0; v < toy.V.rows(); ++v)
    if (toy.V(v, 2) <= contact_tol) touching.emplace_back(toy.V(v, 0), toy.V(v, 1));
  return tipping_angle_deg(convex_hull_2d(touching), solid_mass(toy.V, toy.F).centre, 0.0);
}

}  // namespace cs
