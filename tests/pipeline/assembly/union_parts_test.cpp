// The union of positioned parts: one closed, manifold, oriented solid without self-intersections,
// in one piece, with continuous texture coordinates across the junctions.
#include "pipeline/assembly/union_parts.h"

#include "pipeline/mesh/mesh_checks.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <gtest/gtest.h>

namespace cs {
namespace {

using testing::Spheroid;
using testing::spheroid_mesh;

// Coordinates that are an affine function of position: closest-point interpolation reproduces
// them exactly on the original surfaces, so any error is the union's.
PartSurface part_of(const std::string& name, const TriMesh& mesh) {
  PartSurface p;
  p.name = name;
  p.mesh = mesh;
  p.coords = mesh.V.leftCols<2>();
  p.coords.col(1).array() += 0.25 * mesh.V.col(2).array();
  p.ill_textured.assign(static_cast<size_t>(mesh.F.rows()), 0);
  return p;
}

Spheroid spheroid(Eigen::Vector3d centre, double a, double b, Eigen::Vector3d axis) {
  Spheroid s;
  s.center = centre;
  s.long_semi_axis = a;
  s.short_semi_axis = b;
  s.long_axis = axis.normalized();
  s.normal = Eigen::Vector3d::UnitZ();
  if (std::abs(s.long_axis.z()) > 0.9) s.normal = Eigen::Vector3d::UnitX();
  s.normal = (s.normal - s.normal.dot(s.long_axis) * s.long_axis).normalized();
  return s;
}

double tetra_volume(const TriMesh& m) { return check_mesh(m, {false}).volume; }

void expect_valid_solid(const TriMesh& mesh) {
  const MeshChecks c = check_mesh(mesh);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.volume, 0.0);
}

TEST(UnionParts, BodyAndHeadMakeOneSolidWithContinuousCoordinates) {
  const TriMesh body = spheroid_mesh(spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), 48, 96);
  const TriMesh head = spheroid_mesh(spheroid({450, 330, 10}, 70, 60, {1, 1, 0}), 40, 80);
  const UnionResult u = union_parts({part_of("body", body), part_of("head", head)});
  ASSERT_TRUE(u.ok()) << u.error;
  expect_valid_solid(u.mesh);
  const double vb = tetra_volume(body), vh = tetra_volume(head), v = tetra_volume(u.mesh);
  EXPECT_GT(v, std::max(vb, vh));
  EXPECT_LT(v, vb + vh);
  ASSERT_EQ(u.corner_coords.rows(), 3 * u.mesh.F.rows());
  ASSERT_EQ(u.face_part.size(), static_cast<size_t>(u.mesh.F.rows()));
  // The parts' coordinates are continuous, so the union's corners of one vertex agree, and away
  // from the junction they are exactly the parts' own.
  Eigen::MatrixX2d at_vertex = Eigen::MatrixX2d::Constant(u.mesh.V.rows(), 2, NAN);
  int outside = 0, junction = 0, exact = 0;
  for (Eigen::Index f = 0; f < u.mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v2 = u.mesh.F(f, k);
      const Eigen::Vector2d c = u.corner_coords.row(3 * f + k);
      if (std::isnan(at_vertex(v2, 0))) {
        at_vertex.row(v2) = c;
      } else {
        EXPECT_LT((at_vertex.row(v2).transpose() - c).norm(), 1e-6) << v2;
      }
      if (u.junction[static_cast<size_t>(v2)]) {
        ++junction;
        continue;
      }
      ++outside;
      // Remeshing next to the band may slide a vertex along the surface: its coordinates are
      // those of its closest point on the part, within the surface's sagitta.
      const Eigen::Vector2d expected(u.mesh.V(v2, 0), u.mesh.V(v2, 1) + 0.25 * u.mesh.V(v2, 2));
      const double error = (c - expected).norm();
      EXPECT_LT(error, 0.25) << v2;
      exact += error < 1e-6;
    }
  }
  EXPECT_GT(junction, 60);
  EXPECT_GT(outside, 3000);
  EXPECT_GT(exact, 0.97 * outside);
  // No seam: along every edge the coordinates change no more than the positions do (the map is
  // 1-Lipschitz per axis here, with a little room for the harmonic stitch).
  const Eigen::MatrixX2i E = mesh_edges(u.mesh.F);
  double worst = 0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const double dc = (at_vertex.row(E(e, 0)) - at_vertex.row(E(e, 1))).norm();
    const double dx = (u.mesh.V.row(E(e, 0)) - u.mesh.V.row(E(e, 1))).norm();
    worst = std::max(worst, dc / std::max(dx, 1e-9));
  }
  EXPECT_LT(worst, 2.0);
  // Both parts contribute faces.
  int from_head = 0;
  for (int p : u.face_part) from_head += p == 1;
  EXPECT_GT(from_head, 100);
  EXPECT_LT(from_head, static_cast<int>(u.face_part.size()) - 100);
}

TEST(UnionParts, BodyWithFourLegsIsOnePiece) {
  std::vector<PartSurface> parts{
      part_of("body", spheroid_mesh(spheroid({300, 250, 0}, 150, 70, {1, 0, 0}), 40, 80))};
  int k = 0;
  for (double x : {200.0, 400.0})
    for (double z : {35.0, -35.0})
      parts.push_back(part_of("leg" + std::to_string(k++),
                              spheroid_mesh(spheroid({x, 170, z}, 60, 22, {0.1, 1, 0}), 24, 48)));
  const UnionResult u = union_parts(parts);
  ASSERT_TRUE(u.ok()) << u.error;
  expect_valid_solid(u.mesh);
  EXPECT_TRUE(u.smoothed);
}

TEST(UnionParts, DisjointPartIsRefusedByName) {
  const TriMesh body = spheroid_mesh(spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), 32, 64);
  const TriMesh ear = spheroid_mesh(spheroid({300, 250, 400}, 30, 20, {1, 0, 0}), 16, 32);
  const UnionResult u = union_parts({part_of("body", body), part_of("ear", ear)});
  EXPECT_FALSE(u.ok());
  ASSERT_EQ(u.parts_involved.size(), 1u);
  EXPECT_EQ(u.parts_involved[0], "ear");
  EXPECT_NE(u.error.find("ear"), std::string::npos);
}

TEST(UnionParts, PartInsideItsParentLeavesTheParent) {
  const TriMesh body = spheroid_mesh(spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), 32, 64);
  const TriMesh inner = spheroid_mesh(spheroid({300, 250, 0}, 40, 20, {1, 0, 0}), 16, 32);
  const UnionResult u = union_parts({part_of("body", body), part_of("inner", inner)});
  ASSERT_TRUE(u.ok()) << u.error;
  expect_valid_solid(u.mesh);
  EXPECT_NEAR(tetra_volume(u.mesh), tetra_volume(body), 1e-6 * tetra_volume(body));
}

TEST(UnionParts, SolidsIntersectSeesCrossingAndContainment) {
  const TriMesh body = spheroid_mesh(spheroid({300, 250, 0}, 150, 80, {1, 0, 0}), 24, 48);
  EXPECT_TRUE(solids_intersect(body, spheroid_mesh(spheroid({440, 250, 0}, 40, 30, {1, 0, 0}))));
  EXPECT_TRUE(solids_intersect(body, spheroid_mesh(spheroid({300, 250, 0}, 40, 30, {1, 0, 0}))));
  EXPECT_FALSE(solids_intersect(body, spheroid_mesh(spheroid({300, 250, 200}, 40, 30, {1, 0, 0}))));
}

}  // namespace
}  // namespace cs
