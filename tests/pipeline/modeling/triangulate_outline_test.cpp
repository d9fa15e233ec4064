#include "pipeline/modeling/triangulate_outline.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/modeling/symmetric_mesh.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cs {
namespace {

std::vector<Eigen::Vector2d> blob(int n) {  // a non-convex, clockwise outline
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double t = -2 * M_PI * i / n;
    const double r = 120 + 35 * std::sin(3 * t) + 10 * std::cos(5 * t);
    p.emplace_back(400 + r * std::cos(t), 300 + 0.8 * r * std::sin(t));
  }
  return p;
}

TEST(TriangulateOutline, DenseNearlyEquilateralTrianglesInsideTheOutline) {
  const auto outline = blob(500);
  const OutlineTriangulation tri = triangulate_outline(outline);
  ASSERT_TRUE(tri.ok()) << tri.error;
  EXPECT_GT(tri.F.rows(), 1600);  // paper: more than 1600 triangles per side
  double min_angle = 180, max_area = 0, sum_area = 0;
  for (Eigen::Index f = 0; f < tri.F.rows(); ++f) {
    const Eigen::Vector2d a = tri.V.row(tri.F(f, 0)), b = tri.V.row(tri.F(f, 1)),
                          c = tri.V.row(tri.F(f, 2));
    const double area = 0.5 * ((b - a).x() * (c - a).y() - (c - a).x() * (b - a).y());
    EXPECT_GT(area, 0) << "face " << f << " is not counter-clockwise";
    max_area = std::max(max_area, area);
    sum_area += area;
    const Eigen::Vector2d p[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
      min_angle = std::min(min_angle, std::acos(u.dot(v) / (u.norm() * v.norm())) * 180 / M_PI);
    }
  }
  EXPECT_GE(min_angle, 20.0);                          // bounded in angle
  EXPECT_LT(max_area, 3.0 * sum_area / tri.F.rows());  // capped by area
  // Boundary vertices lie on chords of the outline no longer than the target edge: within the
  // sagitta h^2 / (8 r) of it (here below 0.3 px for a minimum radius of curvature near 30 px).
  for (int b : tri.boundary)
    EXPECT_LT(testing::distance_to_polygon(outline, tri.V.row(b).transpose()), 0.3);
}

TEST(TriangulateOutline, MirroredMeshIsClosedManifoldWithAnInvolutiveMirrorMap) {
  const OutlineTriangulation tri = triangulate_outline(blob(300));
  ASSERT_TRUE(tri.ok());
  const SymmetricPartMesh sym = make_symmetric_mesh(tri);
  EXPECT_EQ(sym.num_seam, static_cast<int>(tri.boundary.size()));
  EXPECT_EQ(sym.num_vertices(), 2 * tri.V.rows() - sym.num_seam);
  for (int v = 0; v < sym.num_vertices(); ++v) {
    EXPECT_EQ(sym.mirror[static_cast<size_t>(sym.mirror[static_cast<size_t>(v)])], v);
    EXPECT_EQ(sym.mirror[static_cast<size_t>(v)] == v, sym.is_seam(v));
  }
  TriMesh m{Eigen::MatrixX3d::Zero(sym.num_vertices(), 3), sym.F};
  m.V.leftCols<2>().topRows(sym.num_seam + sym.num_side) = sym.domain;
  for (int f = 0; f < sym.num_side; ++f) {
    m.V.row(sym.num_seam + f).z() = 1;
    m.V.row(sym.num_seam + sym.num_side + f) << sym.domain(sym.num_seam + f, 0),
        sym.domain(sym.num_seam + f, 1), -1;
  }
  const MeshChecks c = check_mesh(m, {.count_self_intersections = false});
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.components, 1);
}

TEST(TriangulateOutline, RefusesDegenerateOutlines) {
  EXPECT_FALSE(triangulate_outline({{0, 0}, {1, 1}}).ok());
  EXPECT_FALSE(triangulate_outline({{0, 0}, {10, 0}, {20, 0}}).ok());
}

}  // namespace
}  // namespace cs
