// make_printable and its steps (issue #15): the creature's own ground on a quadruped drawn from
// above (its true up is known from how it was posed), the flat base against the analytic
// cross-section of an ellipsoid, a plinth under a figure too thin to stand, and the toy closed,
// manifold and free of self-intersections at the print's height. The end-to-end stand and wall
// checks on built examples are in tests/cli/printable_toy_test.cpp, measured independently.
#include "pipeline/print/make_printable.h"
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/export/print_transform.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/print/creature_ground.h"
#include "pipeline/print/flat_base.h"
#include "pipeline/print/stability.h"
#include "tests/pipeline/assembly/ground_truth_creature.h"
#include "textured_test_mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>

namespace cs {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

void expect_clean_solid(const TriMesh& m) {
  const MeshChecks c = check_mesh(m);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.manifold);
  EXPECT_EQ(c.self_intersections, 0);
  EXPECT_EQ(c.components, 1);
  EXPECT_GT(c.volume, 0);
}

struct Quadruped {
  AssembledCreature assembled;
  std::vector<PrintablePart> parts;
  Eigen::Vector3d true_up;
};

const Quadruped& quadruped_from_above() {
  static const Quadruped q = [] {
    testing::CreatureOptions o;
    o.yaw_deg = 40;
    o.pitch_deg = 20;
    const testing::GroundTruthCreature gt = testing::ground_truth_creature(o);
    Quadruped out;
    // The creature's own up is its Y, turned by the pose (ground_truth_creature.cpp).
    out.true_up = Eigen::AngleAxisd(o.pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                  Eigen::Vector3d::UnitY();
    if (!gt.ok()) return out;
    const CreatureBuild built = build_creature(gt.annotations);
    if (!built.ok()) return out;
    out.assembled = assemble_creature(gt.annotations, gt.drawing, built);
    for (const auto& p : gt.annotations.parts) out.parts.push_back({p.name, p.parent});
    return out;
  }();
  return q;
}

// The plane through the model's four feet, found without the code under test: per leg, the
// vertex lowest along the true up; the normal of the least-squares plane through the four.
Eigen::Vector3d feet_plane_normal(const Quadruped& q) {
  const TriMesh& m = q.assembled.textured.mesh;
  std::vector<Eigen::Vector3d> feet;
  for (int part = 0; part < static_cast<int>(q.parts.size()); ++part) {
    if (q.parts[static_cast<size_t>(part)].name.rfind("leg", 0) != 0) continue;
    Eigen::Vector3d lowest(0, 0, 0);
    double h = 1e300;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      if (q.assembled.face_part[static_cast<size_t>(f)] == part)
        for (int k = 0; k < 3; ++k)
          if (const Eigen::Vector3d v = m.V.row(m.F(f, k)); v.dot(q.true_up) < h) {
            h = v.dot(q.true_up);
            lowest = v;
          }
    feet.push_back(lowest);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : feet) mean += p / static_cast<double>(feet.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : feet) cov += (p - mean) * (p - mean).transpose();
  Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  return n.dot(q.true_up) < 0 ? -n : n;
}

TEST(CreatureGround, AQuadrupedDrawnFromAboveStandsOnItsOwnFeet) {
  const Quadruped& q = quadruped_from_above();
  ASSERT_TRUE(q.assembled.ok()) << q.assembled.error;
  const CreatureGround g = find_creature_ground(q.assembled.textured.mesh);
  const Eigen::Vector3d feet = feet_plane_normal(q);
  // The model's own feet decide (its legs are where the modelling put them), and they are
  // within a few degrees of the truth's.
  EXPECT_LE(angle_deg(g.up, feet), 2.0)
      << "found up " << g.up.transpose() << ", feet plane " << feet.transpose() << ", true up "
      << q.true_up.transpose();
  EXPECT_LE(angle_deg(g.up, q.true_up), 8.0);
  EXPECT_GE(angle_deg(Eigen::Vector3d::UnitY(), q.true_up), 19.9);  // the drawing's up is wrong
  EXPECT_GE(g.tipping_angle_deg, 10.0);
}

TEST(MakePrintable, TheQuadrupedIsAClosedSolidThatStandsWithoutAPlinth) {
  const Quadruped& q = quadruped_from_above();
  ASSERT_TRUE(q.assembled.ok()) << q.assembled.error;
  const PrintableToy toy = make_printable(q.assembled.textured, q.assembled.face_part, q.parts, {});
  ASSERT_TRUE(toy.ok()) << toy.error;
  expect_clean_solid(toy.toy.mesh);
  EXPECT_NEAR(toy.toy.mesh.V.col(2).minCoeff(), 0.0, 1e-9);
  EXPECT_NEAR(toy.toy.mesh.V.col(2).maxCoeff(), 80.0, 1e-6);
  EXPECT_NEAR(toy.report.height_mm, 80.0, 1e-6);
  EXPECT_FALSE(toy.report.plinth);
  EXPECT_GE(toy.report.tipping_angle_deg, 10.0);
  EXPECT_LE(toy.report.cut_mm, 3.0 + 1e-9);
  EXPECT_GT(toy.report.contact_area_mm2, 0.0);
  EXPECT_EQ(toy.face_part.size(), static_cast<size_t>(toy.toy.mesh.F.rows()));
  EXPECT_EQ(toy.toy.face_uv.rows(), toy.toy.mesh.F.rows());
  EXPECT_LE(angle_deg(Eigen::Vector3d(toy.report.up[0], toy.report.up[1], toy.report.up[2]),
                      feet_plane_normal(q)),
            2.0);
}

// Spot (Keenan Crane, CC0, shared/testdata/spot): a model nobody here shaped, posed as it would
// be seen in drawings from the side and from above. Its true up is its own Y, turned by the pose.
std::filesystem::path spot_obj() {
  for (const std::filesystem::path& dir :
       {std::filesystem::path(CS_SOURCE_DIR) / ".." / "shared" / "testdata",
        std::filesystem::path("/work/shared/testdata")})
    if (std::filesystem::exists(dir / "spot" / "spot.obj")) return dir / "spot" / "spot.obj";
  return {};
}

TEST(MakePrintable, SpotPosedFromTheSideAndFromAboveStandsOnItsOwnFourFeet) {
  const std::filesystem::path obj = spot_obj();
  if (obj.empty()) GTEST_SKIP() << "shared/testdata/spot is not on this machine";
  const PipelineExpected<TexturedMesh> read = read_textured_obj(obj);
  ASSERT_TRUE(read.has_value() && !read->texture.empty())
      << (read ? std::string() : read.error().message);
  const TexturedMesh& spot = *read;
  for (const double pitch : {0.0, 15.0, 30.0}) {
    const Eigen::Matrix3d pose = (Eigen::AngleAxisd(pitch * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    TexturedMesh posed = spot;
    posed.mesh.V = 300.0 * spot.mesh.V * pose.transpose();  // about 500 px tall
    const PrintableToy toy = make_printable(posed, {}, {}, {});
    ASSERT_TRUE(toy.ok()) << toy.error;
    const Eigen::Vector3d up(toy.report.up[0], toy.report.up[1], toy.report.up[2]);
    EXPECT_LE(angle_deg(up, pose * Eigen::Vector3d::UnitY()), 2.0) << "pitch " << pitch;
    EXPECT_FALSE(toy.report.plinth) << "pitch " << pitch;
    EXPECT_GE(toy.report.tipping_angle_deg, 10.0) << "pitch " << pitch;
    expect_clean_solid(toy.toy.mesh);
  }
}

TEST(FlatBase, CutsAnEllipsoidToItsAnalyticCrossSectionAndClosesIt) {
  testing::EllipsoidSpec spec;
  spec.rings = 60;
  spec.segments = 90;
  TexturedMesh m = testing::textured_ellipsoid(spec);
  // Print frame by hand: x = X, y = -Z, z = Y - lowest; radii 60 (x), 40 (y), 100 (z).
  m.mesh.V = m.mesh.V * drawing_to_print_rotation().transpose();
  m.mesh.V.col(2).array() -= m.mesh.V.col(2).minCoeff();
  const double cut = 10.0;
  const FlatBase base = cut_flat_base(m, {}, cut, {0});
  ASSERT_TRUE(base.ok()) << base.error;
  expect_clean_solid(base.toy.mesh);
  EXPECT_GE(base.toy.mesh.V.col(2).minCoeff(), cut - 1e-6);
  ASSERT_EQ(base.rim_loops.size(), 1u);
  // Section of x^2/60^2 + y^2/40^2 + (z-100)^2/100^2 = 1 at z = 10: an ellipse with semi-axes
  // scaled by sqrt(1 - 0.81); the polygon of the mesh lies inside it, within its facets.
  const double k = std::sqrt(1.0 - 0.81);
  const double exact = M_PI * 60 * k * 40 * k;
  EXPECT_NEAR(base.contact_area, exact, 0.03 * exact);
  EXPECT_LE(base.contact_area, exact);
}

TEST(MakePrintable, AFigureTooThinToStandGetsTheSmallestPlinthThatStandsIt) {
  testing::EllipsoidSpec spec;
  spec.rings = 40;
  spec.segments = 48;
  spec.radii = {30.0, 200.0, 12.0};  // a flat, tall figure: 4:1 front, 6:1 side
  const TexturedMesh m = testing::textured_ellipsoid(spec);
  const PrintableToy toy = make_printable(m, {}, {}, {});
  ASSERT_TRUE(toy.ok()) << toy.error;
  EXPECT_TRUE(toy.report.plinth);
  EXPECT_GE(toy.report.tipping_angle_deg, 10.0);
  EXPECT_LE(toy.report.tipping_angle_deg, 16.0);  // not a plate far bigger than it needs
  expect_clean_solid(toy.toy.mesh);
  EXPECT_NEAR(toy.toy.mesh.V.col(2).maxCoeff(), 80.0, 1e-6);
  // Independently: the plinth's bottom is the footprint, and the centre of mass lies over it.
  std::vector<Eigen::Vector2d> bottom;
  for (Eigen::Index v = 0; v < toy.toy.mesh.V.rows(); ++v)
    if (toy.toy.mesh.V(v, 2) < 1e-9)
      bottom.emplace_back(toy.toy.mesh.V(v, 0), toy.toy.mesh.V(v, 1));
  const SolidMass mass = solid_mass(toy.toy.mesh.V, toy.toy.mesh.F);
  EXPECT_NEAR(tipping_angle_deg(convex_hull_2d(bottom), mass.centre, 0.0),
              toy.report.tipping_angle_deg, 0.05);
}

TEST(MakePrintable, ABallNeedsNoFixAndKeepsItsShape) {
  testing::EllipsoidSpec spec;
  spec.rings = 40;
  spec.segments = 48;
  spec.radii = {100.0, 100.0, 100.0};
  const PrintableToy toy = make_printable(testing::textured_ellipsoid(spec), {}, {}, {});
  ASSERT_TRUE(toy.ok()) << toy.error;
  EXPECT_EQ(toy.report.thickened_area_share, 0.0);
  EXPECT_GE(toy.report.min_wall_before_mm, 70.0);
  EXPECT_FALSE(toy.report.plinth);
  EXPECT_GE(toy.report.tipping_angle_deg, 10.0);
  expect_clean_solid(toy.toy.mesh);
}

TEST(PrintRotation, TurnsTheCreaturesUpOntoZAndKeepsTheDrawingsViewInFront) {
  EXPECT_LE((print_rotation({0, 1, 0}) - drawing_to_print_rotation()).norm(), 1e-15);
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, 0.9, 0.4).normalized();
  const Eigen::Matrix3d r = print_rotation(up);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_LE((r * up - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((r * Eigen::Vector3d::UnitZ()).y(), 0);  // the viewer stands on the plate's -y side
}

TEST(SmallParts, TheCylinderOf16Cfr1501) {
  EXPECT_TRUE(fits_small_parts_cylinder({10, 10, 10}));
  EXPECT_TRUE(fits_small_parts_cylinder({40, 10, 10}));
  EXPECT_FALSE(fits_small_parts_cylinder({60, 10, 10}));
  EXPECT_TRUE(fits_small_parts_cylinder({30, 10, 30}));
  EXPECT_FALSE(fits_small_parts_cylinder({35, 5, 35}));
}

TEST(MakePrintable, AMeshTheWallCheckCannotReadStillPrintsAndSaysSo) {
  testing::EllipsoidSpec spec;
  spec.radii = {100.0, 100.0, 100.0};
  TexturedMesh m = testing::textured_ellipsoid(spec);
  m.mesh.F.row(7) = m.mesh.F.row(7).reverse().eval();  // one face turned inside out
  const PrintableToy toy = make_printable(m, {}, {}, {});
  ASSERT_TRUE(toy.ok()) << toy.error;
  bool said = false;
  for (const auto& w : toy.warnings) said |= w.find("walls not checked") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_NEAR(toy.toy.mesh.V.col(2).maxCoeff(), 80.0, 1e-6);
}

TEST(MakePrintable, RefusesAnEmptyCreature) { EXPECT_FALSE(make_printable({}, {}, {}, {}).ok()); }

}  // namespace
}  // namespace cs
