#include "pipeline/export/print_transform.h"

#include "textured_test_mesh.h"

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace cs {
namespace {

TEST(PrintTransform, HandComputedNumbers) {
  // Y spans 20..60 px (40 px -> 80 mm: s = 2); X centre 20, Z centre -5.
  Eigen::MatrixX3d V(3, 3);
  V << 10, 20, 5,   //
      30, 60, -15,  //
      20, 40, 0;
  PrintTransformOptions options;
  options.print_height_mm = 80.0;
  options.plate_centre_mm = {125.0, 105.0};
  const PrintTransform t = print_transform(V, options);
  ASSERT_TRUE(t.ok()) << t.error;
  EXPECT_DOUBLE_EQ(t.scale, 2.0);
  EXPECT_DOUBLE_EQ(t.translation.x(), 85.0);   // 125 - 2 * 20
  EXPECT_DOUBLE_EQ(t.translation.y(), 95.0);   // 105 + 2 * (-5)
  EXPECT_DOUBLE_EQ(t.translation.z(), -40.0);  // -2 * 20
  const Eigen::MatrixX3d P = t.apply(V);
  EXPECT_NEAR((P.row(0) - Eigen::RowVector3d(105, 85, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((P.row(1) - Eigen::RowVector3d(145, 125, 80)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((P.row(2) - Eigen::RowVector3d(125, 95, 40)).norm(), 0.0, 1e-12);
  // The point, matrix and batch forms agree.
  const Eigen::Vector4d h = t.matrix() * Eigen::Vector4d(30, 60, -15, 1);
  EXPECT_NEAR((h.head<3>() - t.apply(Eigen::Vector3d(30, 60, -15))).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(h.w(), 1.0);
}

TEST(PrintTransform, HeightFloorAndCentreOnAGeneratedSolid) {
  const TexturedMesh m = testing::textured_ellipsoid();  // 120 x 200 x 80 px around (300,400,10)
  PrintTransformOptions options;
  options.print_height_mm = 57.5;
  options.plate_centre_mm = {90.0, 70.0};
  const PrintTransform t = print_transform(m.mesh.V, options);
  ASSERT_TRUE(t.ok()) << t.error;
  EXPECT_NEAR(t.scale, 57.5 / 200.0, 1e-12);
  const Eigen::MatrixX3d P = t.apply(m.mesh.V);
  const Eigen::RowVector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  EXPECT_NEAR(lo.z(), 0.0, 1e-9);
  EXPECT_NEAR(hi.z() - lo.z(), 57.5, 1e-9);
  EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 90.0, 1e-9);
  EXPECT_NEAR(0.5 * (lo.y() + hi.y()), 70.0, 1e-9);
  // Widths scale with s: X extent 120 px, Z extent (the depth, printer y) 80 px.
  EXPECT_NEAR(hi.x() - lo.x(), 120.0 * t.scale, 1e-9);
  EXPECT_NEAR(hi.y() - lo.y(), 80.0 * t.scale, 1e-9);
  // The drawing's front (+Z, toward the viewer) faces the printer's -y; its up is +z.
  EXPECT_NEAR(
      (drawing_to_print_rotation() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitY()).norm(),
      0.0, 1e-15);
  EXPECT_NEAR(drawing_to_print_rotation().determinant(), 1.0, 1e-15);
}

TEST(PrintTransform, RefusesWhatItCannotScale) {
  PrintTransformOptions options;
  EXPECT_FALSE(print_transform(Eigen::MatrixX3d(0, 3), options).ok());
  Eigen::MatrixX3d flat(3, 3);
  flat << 0, 5, 0, 1, 5, 0, 0, 5, 1;  // all at Y = 5
  EXPECT_NE(print_transform(flat, options).error.find("no height"), std::string::npos);
  Eigen::MatrixX3d V(2, 3);
  V << 0, 0, 0, 1, 1, 1;
  options.print_height_mm = -3;
  EXPECT_FALSE(print_transform(V, options).ok());
  options.print_height_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(print_transform(V, options).ok());
  options.print_height_mm = 80;
  V(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(print_transform(V, options).ok());
}

}  // namespace
}  // namespace cs
