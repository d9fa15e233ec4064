#include "pipeline/print/plinth.h"

#include "pipeline/print/planar_cap.h"
#include "pipeline/print/stability.h"

#include <Eigen/Geometry>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace cs {
namespace {

std::vector<Eigen::Vector2d> oval(const Plinth& p, int segments) {
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < segments; ++k) {
    const double t = 2 * M_PI * k / segments;
    out.push_back(p.centre + p.axes * Eigen::Vector2d(p.a * std::cos(t), p.b * std::sin(t)));
  }
  return out;
}

std::vector<Eigen::Vector2d> rim_points(const FlatBase& base) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& loop : base.rim_loops)
    for (int v : loop) out.emplace_back(base.toy.mesh.V(v, 0), base.toy.mesh.V(v, 1));
  return out;
}

bool contains_with_margin(const Plinth& p, const std::vector<Eigen::Vector2d>& points, double m) {
  for (const auto& q : points) {
    const Eigen::Vector2d l = p.axes.transpose() * (q - p.centre);
    const double x = std::abs(l.x()) + m, y = std::abs(l.y()) + m;
    if ((x * x) / (p.a * p.a) + (y * y) / (p.b * p.b) > 1.0) return false;
  }
  return true;
}

// Tipping angle of toy + plinth: their joint centre of mass over the oval.
double joint_tipping_deg(const Plinth& p, const SolidMass& toy, const PlinthOptions& o) {
  const auto polygon = oval(p, o.segments);
  const double plinth_volume = polygon_area(polygon) * o.thickness_mm;
  const Eigen::Vector3d plinth_centre(p.centre.x(), p.centre.y(), 0.5 * o.thickness_mm);
  const Eigen::Vector3d c =
      (toy.volume * toy.centre + plinth_volume * plinth_centre) / (toy.volume + plinth_volume);
  return tipping_angle_deg(polygon, c, 0.0);
}

}  // namespace

SolidMass cut_solid_mass(const TriMesh& toy, double level) {
  // With the origin on the cut plane, the missing cap adds nothing to either integral.
  Eigen::MatrixX3d V = toy.V;
  V.col(2).array() -= level;
  SolidMass m = solid_mass(V, toy.F);
  m.centre.z() += level;
  return m;
}

Plinth size_plinth(const FlatBase& raised, const PlinthOptions& options) {
  Plinth p;
  const SolidMass toy = cut_solid_mass(raised.toy.mesh, options.thickness_mm);
  p.centre = toy.centre.head<2>();
  // Axes along the toy's shadow: a frontal figure gets an oval wide across its front.
  const Eigen::MatrixX2d xy = raised.toy.mesh.V.leftCols<2>().rowwise() - p.centre.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> pca(xy.transpose() * xy);
  p.axes = pca.eigenvectors().rowwise().reverse();  // major axis first
  if (p.axes.determinant() < 0) p.axes.col(1) *= -1;
  const double r = std::tan(options.min_tipping_deg * M_PI / 180.0) * toy.centre.z();
  p.a = p.b = std::max(r, options.margin_mm);
  const auto rim = rim_points(raised);
  for (int i = 0; i < 200 && !contains_with_margin(p, rim, options.margin_mm); ++i) {
    p.a *= 1.03;
    p.b *= 1.03;
  }
  for (int i = 0; i < 200; ++i) {
    p.tipping_angle_deg = joint_tipping_deg(p, toy, options);
    if (p.tipping_angle_deg >= options.min_tipping_deg) break;
    p.a *= 1.02;
    p.b *= 1.02;
  }
  p.area_mm2 = M_PI * p.a * p.b;
  return p;
}

std::string join_plinth(FlatBase& raised, const Plinth& plinth, const PlinthOptions& options) {
  TexturedMesh& m = raised.toy;
  const auto ring = oval(plinth, options.segments);
  const int n = options.segments;
  const Eigen::Index v0 = m.mesh.V.rows();
  m.mesh.V.conservativeResize(v0 + 2 * n, 3);
  for (int k = 0; k < n; ++k) {
    m.mesh.V.row(v0 + k) << ring[static_cast<size_t>(k)].x(), ring[static_cast<size_t>(k)].y(),
        options.thickness_mm;
    m.mesh.V.row(v0 + n + k) << ring[static_cast<size_t>(k)].x(), ring[static_cast<size_t>(k)].y(),
        0.0;
  }
  // The top: the oval less the feet, sharing the feet's rim vertices.
  std::vector<std::vector<Eigen::Vector2d>> loops{ring};
  std::vector<int> ids;
  for (int k = 0; k < n; ++k) ids.push_back(static_cast<int>(v0) + k);
  for (const auto& loop : raised.rim_loops) {
    loops.emplace_back();
    for (int v : loop) {
      loops.back().emplace_back(m.mesh.V(v, 0), m.mesh.V(v, 1));
      ids.push_back(v);
    }
  }
  const PlanarTriangulation top = triangulate_nested_loops(loops);
  if (!top.ok()) return "plinth: " + top.error;
  const PlanarTriangulation bottom = triangulate_nested_loops({ring});
  if (!bottom.ok()) return "plinth: " + bottom.error;
  std::vector<Eigen::Vector3i> faces, corners;
  for (Eigen::Index i = 0; i < top.F.rows(); ++i) {
    faces.emplace_back(ids[static_cast<size_t>(top.F(i, 0))], ids[static_cast<size_t>(top.F(i, 1))],
                       ids[static_cast<size_t>(top.F(i, 2))]);
    corners.emplace_back(Eigen::Vector3i::Constant(options.top_uv));
  }
  for (Eigen::Index i = 0; i < bottom.F.rows(); ++i) {  // facing down
    const int o = static_cast<int>(v0) + n;
    faces.emplace_back(o + bottom.F(i, 0), o + bottom.F(i, 2), o + bottom.F(i, 1));
    corners.emplace_back(Eigen::Vector3i::Constant(options.top_uv));
  }
  for (int k = 0; k < n; ++k) {  // the side, outward
    const int t0 = static_cast<int>(v0) + k, t1 = static_cast<int>(v0) + (k + 1) % n;
    const int b0 = t0 + n, b1 = t1 + n;
    faces.emplace_back(b0, b1, t1);
    faces.emplace_back(b0, t1, t0);
    corners.insert(corners.end(), 2, Eigen::Vector3i::Constant(options.side_uv));
  }
  const Eigen::Index f0 = m.mesh.F.rows(), added = static_cast<Eigen::Index>(faces.size());
  m.mesh.F.conservativeResize(f0 + added, 3);
  m.face_uv.conservativeResize(f0 + added, 3);
  for (Eigen::Index i = 0; i < added; ++i) {
    m.mesh.F.row(f0 + i) = faces[static_cast<size_t>(i)];
    m.face_uv.row(f0 + i) = corners[static_cast<size_t>(i)];
    raised.face_part.push_back(-2);
    m.ill_textured.push_back(0);
  }
  return {};
}

}  // namespace cs
