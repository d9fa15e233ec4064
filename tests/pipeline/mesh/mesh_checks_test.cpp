#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/mesh/surface_distance.h"

#include <gtest/gtest.h>

namespace cs {
namespace {

TriMesh cube(double size, Eigen::Vector3d origin = Eigen::Vector3d::Zero()) {
  TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) = (origin + size * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1)).transpose();
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
      1, 3, 5, 3, 7, 5;
  return m;
}

TriMesh concat(const TriMesh& a, const TriMesh& b) {
  TriMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

TEST(MeshChecks, CubeIsAClosedManifoldSolidOfItsVolume) {
  const MeshChecks c = check_mesh(cube(2));
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_NEAR(c.volume, 8.0, 1e-12);
}

TEST(MeshChecks, OpenAndInvertedMeshesAreReported) {
  TriMesh open = cube(1);
  open.F.conservativeResize(11, 3);
  const MeshChecks c = check_mesh(open);
  EXPECT_FALSE(c.closed);
  EXPECT_FALSE(c.manifold);
  TriMesh inverted = cube(1);
  inverted.F.col(1).swap(inverted.F.col(2));
  EXPECT_LT(check_mesh(inverted).volume, 0);
}

TEST(MeshChecks, OverlappingCubesIntersectAndSeparateOnesDoNot) {
  const MeshChecks overlapping = check_mesh(concat(cube(2), cube(2, {1, 1, 1})));
  EXPECT_GT(overlapping.self_intersections, 0);
  EXPECT_EQ(overlapping.components, 2);
  const MeshChecks apart = check_mesh(concat(cube(1), cube(1, {3, 0, 0})));
  EXPECT_EQ(apart.self_intersections, 0);
  EXPECT_EQ(apart.components, 2);
  EXPECT_TRUE(apart.closed);
}

TEST(MeshChecks, NonManifoldVertexIsDetected) {
  // Two cubes sharing one corner vertex: every edge has two faces, but the vertex has two fans.
  TriMesh a = cube(1), b = cube(1, {1, 1, 1});
  TriMesh m = concat(a, b);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == 8) m.F(f, k) = 7;  // b's corner 0 is a's corner 7
  const MeshChecks c = check_mesh(m, {.count_self_intersections = false});
  EXPECT_TRUE(c.closed);
  EXPECT_FALSE(c.manifold);
}

TEST(SurfaceDistance, IdenticalMeshesAreAtZeroAndShiftedOnesAtTheShift) {
  const TriMesh a = cube(10);
  EXPECT_NEAR(symmetric_surface_distance(a, a, {.samples_per_mesh = 2000}).max, 0.0, 1e-9);
  const SurfaceDistance d =
      symmetric_surface_distance(a, cube(10, {0, 0, 0.5}), {.samples_per_mesh = 4000});
  EXPECT_GT(d.mean, 0.05);
  EXPECT_LE(d.max, 0.5 + 1e-9);
  EXPECT_NEAR(bounding_box_diagonal(a), std::sqrt(300.0), 1e-12);
}

}  // namespace
}  // namespace cs
