#include "pipeline/texture/harmonic_texture.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cs {
namespace {

TEST(HarmonicTexture, DirichletVerticesSitExactlyOnTheirTargetsAndFreeVerticesAreHarmonic) {
  const auto part = testing::sphere_part({200, 150, 0}, 80, 0);
  // Move the targets off the projection, so that "exactly" means the constraint, not the start.
  std::vector<ProjectionConstraint> constraints = part.constraints;
  for (auto& c : constraints) c.target += Eigen::Vector2d(0.37, -0.21);
  const auto h = harmonic_texture_coords(part.mesh, constraints);
  ASSERT_TRUE(h.ok()) << h.error;
  ASSERT_EQ(h.coords.rows(), part.mesh.V.rows());
  EXPECT_EQ(h.unanchored_vertices, 0);
  for (const auto& c : constraints) {
    EXPECT_EQ(h.fixed[static_cast<size_t>(c.vertex)], 1);
    EXPECT_EQ(h.coords(c.vertex, 0), c.target.x());
    EXPECT_EQ(h.coords(c.vertex, 1), c.target.y());
  }
  const Eigen::SparseMatrix<double> L = texture_laplacian(part.mesh);
  const Eigen::MatrixX2d residual = L * h.coords;
  double worst = 0;
  int free = 0;
  for (int v = 0; v < part.mesh.V.rows(); ++v) {
    if (h.fixed[static_cast<size_t>(v)]) continue;
    ++free;
    worst = std::max(worst, residual.row(v).norm() / L.coeff(v, v));
  }
  EXPECT_EQ(free, part.mesh.V.rows() - static_cast<int>(constraints.size()));
  EXPECT_LT(worst, 1e-8);  // pixels: the residual relative to the vertex's total weight
}

TEST(HarmonicTexture, MapObeysTheMaximumPrincipleAndKeepsTheFrontHalfUnfolded) {
  // At angle 0 the equator is the silhouette: each hemisphere maps into the outline's disc.
  const auto part = testing::sphere_part({200, 150, 0}, 80, 0, 40, 80);
  const auto h = harmonic_texture_coords(part.mesh, part.constraints);
  ASSERT_TRUE(h.ok());
  const Eigen::Vector2d centre(200, 150);
  for (int v = 0; v < part.mesh.V.rows(); ++v)
    EXPECT_LE((h.coords.row(v).transpose() - centre).norm(), 80 + 1e-9) << v;
  // North pole (the front's centre) maps onto the disc's centre by symmetry.
  EXPECT_LT((h.coords.row(0).transpose() - centre).norm(), 1e-6);
  // The front half is not folded: every front face keeps a counter-clockwise image.
  for (int f = 0; f < part.mesh.F.rows(); ++f) {
    const Eigen::Vector3d z(part.mesh.V(part.mesh.F(f, 0), 2), part.mesh.V(part.mesh.F(f, 1), 2),
                            part.mesh.V(part.mesh.F(f, 2), 2));
    if (z.minCoeff() < 0) continue;
    const Eigen::Vector2d a = h.coords.row(part.mesh.F(f, 0)), b = h.coords.row(part.mesh.F(f, 1)),
                          c = h.coords.row(part.mesh.F(f, 2));
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    EXPECT_GT(area2, 0) << f;
  }
  // Harmonic, not orthographic: near the outline the front is spread out, so the texel
  // stretch seen from the side drops (the ring next to the equator moves inward).
  const int near_equator = 2 + (19 - 1) * 80;  // ring 19 of 40 (20 is the equator), segment 0
  const double projected = (part.mesh.V.row(near_equator).head<2>().transpose() - centre).norm();
  const double harmonic = (h.coords.row(near_equator).transpose() - centre).norm();
  EXPECT_LT(harmonic, projected - 1.0);
}

TEST(HarmonicTexture, ObtuseAndDegenerateTrianglesKeepAPositiveDefiniteSystem) {
  auto part = testing::sphere_part({200, 150, 0}, 80, 0, 16, 32);
  // Squash the sphere into a thin lens: many obtuse triangles, negative raw cotangent weights.
  part.mesh.V.col(2) *= 0.05;
  // And a degenerate (zero-area) face: two vertices made coincident.
  part.mesh.V.row(5) = part.mesh.V.row(4);
  const Eigen::SparseMatrix<double> L = texture_laplacian(part.mesh);
  for (int k = 0; k < L.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it)
      if (it.row() != it.col()) {
        EXPECT_LT(it.value(), 0.0);
      }
  const auto h = harmonic_texture_coords(part.mesh, part.constraints);
  ASSERT_TRUE(h.ok()) << h.error;
  EXPECT_TRUE(h.coords.allFinite());
  for (int v = 0; v < part.mesh.V.rows(); ++v)
    EXPECT_LE((h.coords.row(v).transpose() - Eigen::Vector2d(200, 150)).norm(), 80 + 1e-9);
}

TEST(HarmonicTexture, UnanchoredComponentsKeepTheProjectionAndBadInputIsRefused) {
  const auto a = testing::sphere_part({100, 100, 0}, 40, 0, 8, 16);
  const auto b = testing::sphere_part({300, 100, 0}, 40, 0, 8, 16);
  const TriMesh both = testing::concatenate({&a.mesh, &b.mesh});
  const auto h = harmonic_texture_coords(both, a.constraints);  // none on b
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h.unanchored_vertices, b.mesh.V.rows());
  const int b0 = static_cast<int>(a.mesh.V.rows());
  EXPECT_EQ(h.coords.bottomRows(b.mesh.V.rows()), both.V.bottomRows(b.mesh.V.rows()).leftCols<2>());
  EXPECT_EQ(h.coords.row(b0).x(), both.V(b0, 0));

  EXPECT_FALSE(harmonic_texture_coords(a.mesh, {{-1, {0, 0}}}).ok());
  EXPECT_FALSE(harmonic_texture_coords(a.mesh, {{static_cast<int>(a.mesh.V.rows()), {0, 0}}}).ok());
  EXPECT_FALSE(harmonic_texture_coords(a.mesh, {{0, {NAN, 0}}}).ok());
  TriMesh broken = a.mesh;
  broken.F(0, 0) = 100000;
  EXPECT_FALSE(harmonic_texture_coords(broken, a.constraints).ok());
  // Duplicate constraints on one vertex: the mean of the targets.
  const auto d = harmonic_texture_coords(a.mesh, {{3, {10, 20}}, {3, {12, 24}}});
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d.coords(3, 0), 11);
  EXPECT_DOUBLE_EQ(d.coords(3, 1), 22);
}

}  // namespace
}  // namespace cs
