#include "pipeline/print/plinth.h"

#include "pipeline/core/polygon.h"
#include "pipeline/print/planar_cap.h"
#include "pipeline/print/stability.h"

#include <Eigen/Geometry>

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <optional>

namespace cs {
namespace {

// The oval's polygon, counter-clockwise, `inset` mm inside its semi-axes.
std::vector<Eigen::Vector2d> oval(const Plinth& p, int segments, double inset = 0.0) {
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < segments; ++k) {
    const double t = 2 * M_PI * k / segments;
    out.push_back(p.centre + p.axes * Eigen::Vector2d((p.a - inset) * std::cos(t),
                                                      (p.b - inset) * std::sin(t)));
  }
  return out;
}

// The chamfer round the plinth's top and bottom edges: prints without an elephant's foot and
// shades without a hard rim.
double chamfer(const PlinthOptions& o) { return std::min(0.6, 0.25 * o.thickness_mm); }

// The rim point farthest outside the oval shrunk by `m` (as |x|, |y| in the oval's frame, m
// added), or none when every point is inside.
std::optional<Eigen::Vector2d> farthest_outside(const Plinth& p,
                                                const std::vector<Eigen::Vector2d>& points,
                                                double m) {
  std::optional<Eigen::Vector2d> worst;
  double worst_value = 1.0;
  for (const auto& q : points) {
    const Eigen::Vector2d l = p.axes.transpose() * (q - p.centre);
    const double x = std::abs(l.x()) + m, y = std::abs(l.y()) + m;
    const double value = (x * x) / (p.a * p.a) + (y * y) / (p.b * p.b);
    if (value > worst_value) {
      worst_value = value;
      worst = Eigen::Vector2d(x, y);
    }
  }
  return worst;
}

// Tipping angle of toy + plinth: their joint centre of mass over the oval.
double joint_tipping_deg(const Plinth& p, const SolidMass& toy, const PlinthOptions& o) {
  const auto polygon = oval(p, o.segments, chamfer(o));  // the bottom that touches the plate
  const double plinth_volume = std::abs(polygon::signed_area(oval(p, o.segments))) * o.thickness_mm;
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
  // Grow one semi-axis at a time, so that the oval stays the smallest that holds the feet and
  // then the one that stands it: a frontal figure gets depth, not more width.
  p.a = p.b = options.margin_mm + chamfer(options);
  std::vector<Eigen::Vector2d> rim;
  for (const auto& loop : rim_polygons(raised)) rim.insert(rim.end(), loop.begin(), loop.end());
  const double m = options.margin_mm + chamfer(options);
  for (int i = 0; i < 600; ++i) {
    const std::optional<Eigen::Vector2d> out = farthest_outside(p, rim, m);
    if (!out) break;
    (out->x() / p.a >= out->y() / p.b ? p.a : p.b) *= 1.03;
  }
  for (int i = 0; i < 600; ++i) {
    p.tipping_angle_deg = joint_tipping_deg(p, toy, options);
    if (p.tipping_angle_deg >= options.min_tipping_deg) break;
    Plinth wider = p, deeper = p;
    wider.a *= 1.02;
    deeper.b *= 1.02;
    p = joint_tipping_deg(wider, toy, options) >= joint_tipping_deg(deeper, toy, options) ? wider
                                                                                          : deeper;
  }
  p.area_mm2 = M_PI * (p.a - chamfer(options)) * (p.b - chamfer(options));
  return p;
}

std::string join_plinth(FlatBase& raised, const Plinth& plinth, const PlinthOptions& options) {
  TexturedMesh& m = raised.toy;
  const int n = options.segments;
  const double c = chamfer(options), t = options.thickness_mm;
  // Rings from the top down: the top's edge, the side's top and bottom, the bottom's edge.
  const std::array<std::pair<double, double>, 4> rings{
      {{t, c}, {t - c, 0.0}, {c, 0.0}, {0.0, c}}};  // (z, inset)
  const Eigen::Index v0 = m.mesh.V.rows();
  m.mesh.V.conservativeResize(v0 + 4 * n, 3);
  for (int r = 0; r < 4; ++r) {
    const auto ring = oval(plinth, n, rings[static_cast<size_t>(r)].second);
    for (int k = 0; k < n; ++k)
      m.mesh.V.row(v0 + r * n + k) << ring[static_cast<size_t>(k)].x(),
          ring[static_cast<size_t>(k)].y(), rings[static_cast<size_t>(r)].first;
  }
  const auto vertex = [&](int r, int k) { return static_cast<int>(v0) + r * n + (k % n); };
  // The top: the inset oval less the feet, sharing the feet's rim vertices.
  std::vector<std::vector<Eigen::Vector2d>> loops{oval(plinth, n, c)};
  std::vector<int> ids;
  for (int k = 0; k < n; ++k) ids.push_back(vertex(0, k));
  for (const auto& loop : rim_polygons(raised)) loops.push_back(loop);
  for (int v : rim_vertices(raised)) ids.push_back(v);
  const PlanarTriangulation top = triangulate_nested_loops(loops);
  if (!top.ok()) return "plinth: " + top.error;
  const PlanarTriangulation bottom = triangulate_nested_loops({oval(plinth, n, c)});
  if (!bottom.ok()) return "plinth: " + bottom.error;
  std::vector<Eigen::Vector3i> faces, corners;
  for (Eigen::Index i = 0; i < top.F.rows(); ++i) {
    faces.emplace_back(ids[static_cast<size_t>(top.F(i, 0))], ids[static_cast<size_t>(top.F(i, 1))],
                       ids[static_cast<size_t>(top.F(i, 2))]);
    corners.emplace_back(Eigen::Vector3i::Constant(options.top_uv));
  }
  for (Eigen::Index i = 0; i < bottom.F.rows(); ++i) {  // facing down
    faces.emplace_back(vertex(3, bottom.F(i, 0)), vertex(3, bottom.F(i, 2)),
                       vertex(3, bottom.F(i, 1)));
    corners.emplace_back(Eigen::Vector3i::Constant(options.top_uv));
  }
  for (int r = 0; r < 3; ++r)  // the chamfers and the side, outward
    for (int k = 0; k < n; ++k) {
      const int t0 = vertex(r, k), t1 = vertex(r, k + 1), b0 = vertex(r + 1, k),
                b1 = vertex(r + 1, k + 1);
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
