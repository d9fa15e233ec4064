// The independent printability checks (printable_checks.h) on solids whose answers are known in
// closed form: boxes on the plate, tilted and tall, a sphere, slabs; 3MF files written here with
// lib3mf; G-code written here and, where prusa-slicer is installed, sliced by it.
#include "tests/pipeline/print/printable_checks.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/export/lib3mf_handle.h"

namespace cs::printcheck {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
double deg(double rad) { return rad * 180 / kPi; }

// An axis-aligned box, outward winding.
TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()),
        ((i & 4) ? hi.z() : lo.z());
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return m;
}

TriangleMesh join(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

// Rotated about the x axis through its vertex mean, then set down with its lowest point on z = 0.
TriangleMesh tilted(TriangleMesh m, double degrees) {
  const Eigen::RowVector3d c = m.V.colwise().mean();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(degrees * kPi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  m.V = ((m.V.rowwise() - c) * r.transpose()).rowwise() + c;
  m.V.col(2).array() -= m.V.col(2).minCoeff();
  return m;
}

// An icosphere (subdivided icosahedron projected onto the sphere), outward winding.
TriangleMesh sphere(const Eigen::Vector3d& centre, double radius, int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]) / 2);
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : f) {
      const int a = middle(tri(0), tri(1)), b = middle(tri(1), tri(2)), c = middle(tri(2), tri(0));
      next.insert(next.end(), {{tri(0), a, c}, {tri(1), b, a}, {tri(2), c, b}, {a, b, c}});
    }
    f = next;
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = (centre + radius * v[i].normalized()).transpose();
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

// A sphere of radius r cut flat by z = 0 at depth d below its centre's bottom point: a rounded
// foot with a flat base. Outward winding; the base is a fan around its centre.
TriangleMesh cut_sphere(double r, double d, int rings = 48, int sectors = 72) {
  const double zc = r - d, th0 = std::acos((r - d) / r);  // the rim's angle from the bottom pole
  TriangleMesh m;
  m.V.resize(2 + rings * sectors, 3);
  m.F.resize(2 * sectors * rings, 3);
  m.V.row(0) << 0, 0, 0;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const double th = th0 + (kPi - th0) * i / rings, ph = 2 * kPi * j / sectors;
      m.V.row(1 + i * sectors + j) << r * std::sin(th) * std::cos(ph),
          r * std::sin(th) * std::sin(ph), i == 0 ? 0.0 : zc - r * std::cos(th);
    }
  const int top = 1 + rings * sectors;
  m.V.row(top) << 0, 0, zc + r;
  const auto at = [&](int i, int j) { return 1 + i * sectors + (j % sectors); };
  int f = 0;
  for (int j = 0; j < sectors; ++j) {
    m.F.row(f++) << 0, at(0, j + 1), at(0, j);
    m.F.row(f++) << at(rings - 1, j), at(rings - 1, j + 1), top;
  }
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      m.F.row(f++) << at(i, j), at(i, j + 1), at(i + 1, j + 1);
      m.F.row(f++) << at(i, j), at(i + 1, j + 1), at(i + 1, j);
    }
  return m;
}

// ---- Mass properties and standing -------------------------------------------------------------

TEST(MassProperties, ComIsVolumeWeightedNotTheVertexMean) {
  // 10 mm and 20 mm cubes side by side: the vertex mean is at x = 22.5, the solid's COM is not.
  const TriangleMesh m = join(box({0, 0, 0}, {10, 10, 10}), box({30, 0, 0}, {50, 20, 20}));
  const MassProperties p = mass_properties(m);
  EXPECT_NEAR(p.volume_mm3, 9000, 1e-9);
  EXPECT_NEAR(p.com.x(), (1000 * 5.0 + 8000 * 40.0) / 9000, 1e-9);
  EXPECT_NEAR(p.com.z(), (1000 * 5.0 + 8000 * 10.0) / 9000, 1e-9);
  EXPECT_NEAR(m.V.col(0).mean(), 22.5, 1e-12);

  const TriangleMesh s = sphere({5, 6, 7}, 10, 4);
  const MassProperties q = mass_properties(s);
  EXPECT_NEAR(q.volume_mm3, 4.0 / 3 * kPi * 1000, 0.01 * 4.0 / 3 * kPi * 1000);
  EXPECT_NEAR((q.com - Eigen::Vector3d(5, 6, 7)).norm(), 0, 1e-9);
}

TEST(StandCheck, BoxOnThePlateStandsFlatWithItsClosedFormTippingAngle) {
  // 40 x 20 x 30: tipping over the long edge, atan(half width / COM height) = atan(10 / 15).
  const StandCheck s = stand_check(box({100, 50, 0}, {140, 70, 30}));
  EXPECT_NEAR(s.mass.volume_mm3, 24000, 1e-9);
  EXPECT_EQ(s.contact_vertices, 4);
  EXPECT_NEAR(s.plane_tilt_deg, 0, 1e-6);
  EXPECT_NEAR(s.hull_area_mm2, 800, 1e-3);
  EXPECT_NEAR(s.contact_area_mm2, 800, 1e-9);
  EXPECT_TRUE(s.com_inside);
  EXPECT_NEAR(s.com_height_mm, 15, 1e-9);
  EXPECT_NEAR(s.com_margin_mm, 10, 1e-4);
  EXPECT_NEAR(s.tipping_angle_deg, deg(std::atan(10.0 / 15)), 1e-4);  // 33.69
  EXPECT_TRUE(s.settled);
  EXPECT_EQ(s.rolls, 0);
  EXPECT_NEAR(s.rest_tilt_deg, 0, 1e-9);
  std::printf("box 40x20x30: tipping %.4f deg (closed form %.4f)\n", s.tipping_angle_deg,
              deg(std::atan(10.0 / 15)));
}

TEST(StandCheck, BoxTiltedByFiveDegreesRollsBackOntoItsBase) {
  const StandCheck s = stand_check(tilted(box({100, 50, 0}, {140, 70, 30}), 5));
  EXPECT_EQ(s.contact_vertices, 2);  // one edge touches
  EXPECT_TRUE(std::isnan(s.plane_tilt_deg));
  EXPECT_FALSE(s.com_inside);
  EXPECT_LT(s.tipping_angle_deg, 0);
  EXPECT_TRUE(s.settled);
  EXPECT_EQ(s.rolls, 1);
  EXPECT_NEAR(s.rest_tilt_deg, 5, 1e-6);
  EXPECT_NEAR(s.rest_tipping_angle_deg, deg(std::atan(10.0 / 15)), 1e-3);
  std::printf("box tilted 5 deg: rest tilt %.6f deg\n", s.rest_tilt_deg);
}

TEST(StandCheck, PlaneFittedToATiltedBaseGivesItsTilt) {
  // With a 5 mm contact band the whole tilted bottom face (1.74 mm high) is in contact.
  StandCheckOptions wide;
  wide.contact_tol_mm = 5;
  const StandCheck s = stand_check(tilted(box({100, 50, 0}, {140, 70, 30}), 5), wide);
  EXPECT_EQ(s.contact_vertices, 4);
  EXPECT_NEAR(s.plane_tilt_deg, 5, 1e-6);
}

TEST(StandCheck, BoxTiltedPastItsTippingAngleFallsOnItsSide) {
  const StandCheck s = stand_check(tilted(box({100, 50, 0}, {140, 70, 30}), 40));
  EXPECT_FALSE(s.com_inside);
  EXPECT_TRUE(s.settled);
  // It falls over its lower edge onto its 40 x 30 side: 90 degrees from its base, 50 from the
  // pose it was set down in.
  EXPECT_NEAR(s.rest_tilt_deg, 50, 1e-6);
  // On that side, COM 10 mm high: atan(15 / 10).
  EXPECT_NEAR(s.rest_tipping_angle_deg, deg(std::atan(15.0 / 10)), 1e-3);
}

TEST(StandCheck, TallThinBoxTipsUnderTenDegrees) {
  const StandCheck s = stand_check(box({0, 0, 0}, {10, 10, 60}));
  EXPECT_TRUE(s.com_inside);
  EXPECT_NEAR(s.tipping_angle_deg, deg(std::atan(5.0 / 30)), 1e-4);  // 9.46
  EXPECT_LT(s.tipping_angle_deg, 10);
}

TEST(StandCheck, InwardWindingIsReportedAndStillMeasured) {
  TriangleMesh m = box({0, 0, 0}, {40, 20, 30});
  m.F.col(1).swap(m.F.col(2));
  const StandCheck s = stand_check(m);
  EXPECT_NEAR(s.mass.volume_mm3, -24000, 1e-9);
  EXPECT_NEAR(s.mass.com.z(), 15, 1e-9);
  EXPECT_NEAR(s.contact_area_mm2, 800, 1e-9);
  EXPECT_NEAR(s.tipping_angle_deg, deg(std::atan(10.0 / 15)), 1e-4);
}

TEST(StandCheck, SphereRestsOnOnePointAndFootprintsAreFound) {
  const TriangleMesh s = sphere({0, 0, 10}, 10, 3);
  const StandCheck c = stand_check(s);
  EXPECT_LE(c.contact_vertices, 2);
  EXPECT_FALSE(c.com_inside);
  EXPECT_EQ(c.contact_area_mm2, 0);
  // Two boxes, one hovering 1 mm: the contact is the first's bottom, the low underside both.
  const TriangleMesh m = join(box({0, 0, 0}, {10, 10, 10}), box({20, 0, 1}, {30, 10, 10}));
  double contact = 0, low = 0;
  for (const auto& t : contact_triangles(m)) contact += polygon_area(t);
  for (const auto& t : low_underside(m, 1.5)) low += polygon_area(t);
  EXPECT_NEAR(contact, 100, 1e-9);
  EXPECT_NEAR(low, 200, 1e-9);
  double hovering = 0;
  for (const auto& t : hovering_underside(m, 1.5)) hovering += polygon_area(t);
  EXPECT_NEAR(hovering, 100, 1e-9);                     // the second box's bottom, 10 mm away
  EXPECT_TRUE(hovering_underside(m, 1.5, 11).empty());  // within 11 mm of the contact: a rim
}

// ---- Walls ------------------------------------------------------------------------------------

TEST(WallCheck, BoxThicknessIsItsSideLengths) {
  const WallCheck w = wall_check(box({0, 0, 0}, {40, 20, 30}), 1.2);
  EXPECT_EQ(w.thin_share, 0);
  EXPECT_EQ(w.miss_share, 0);
  EXPECT_NEAR(w.p1_mm, 20, 1e-9);      // the 40 x 30 sides, 2400 of 5200 mm²
  EXPECT_NEAR(w.median_mm, 30, 1e-9);  // then the 40 x 20 top and bottom
  EXPECT_NEAR(w.area_mm2, 5200, 1e-9);
}

TEST(WallCheck, SlabOfPointEightMillimetresFailsTheFdmMinimum) {
  // Standing on its 40 x 0.8 edge: its two 40 x 40 faces are 0.8 mm apart.
  const WallCheck w = wall_check(box({0, 0, 0}, {40, 0.8, 40}), 1.2);
  EXPECT_NEAR(w.thin_share, 3200 / (3200 + 4 * 32.0), 1e-9);
  EXPECT_NEAR(w.p1_mm, 0.8, 1e-9);
  EXPECT_NEAR(w.thinnest_mm, 0.8, 1e-9);
  EXPECT_NEAR(w.largest_thin_patch_mm2, 1600, 1e-9);  // each big face: they share no vertex
  const WallCheck thick = wall_check(box({0, 0, 0}, {40, 2, 40}), 1.2);
  EXPECT_EQ(thick.thin_share, 0);
  EXPECT_EQ(thick.largest_thin_patch_mm2, 0);
  EXPECT_NEAR(thick.p1_mm, 2, 1e-9);
  std::printf("0.8 mm slab at 1.2: thin share %.4f, p1 %.3f mm; 2 mm slab: p1 %.3f mm\n",
              w.thin_share, w.p1_mm, thick.p1_mm);
}

TEST(WallCheck, FacesOnThePlateAreLeftOutOfTheFreeShare) {
  // Lying flat: top and bottom are both 0.8 apart, but the bottom lies on the plate.
  const WallCheck w = wall_check(box({0, 0, 0}, {40, 40, 0.8}), 1.2);
  EXPECT_NEAR(w.thin_share, 3200 / (3200 + 4 * 32.0), 1e-9);
  EXPECT_NEAR(w.thin_share_free, 1600 / (1600 + 4 * 32.0), 1e-9);
}

TEST(WallCheck, SphereIsItsDiameterThick) {
  const WallCheck w = wall_check(sphere({0, 0, 20}, 10, 4), 3.0);
  EXPECT_EQ(w.miss_share, 0);
  EXPECT_EQ(w.thin_share, 0);
  EXPECT_GT(w.p1_mm, 19.8);
  EXPECT_LE(w.median_mm, 20.0);
  std::printf("sphere r 10: p1 %.3f mm, median %.3f mm, %d faces\n", w.p1_mm, w.median_mm, w.faces);
}

// ---- 3MF --------------------------------------------------------------------------------------

// Writes `m` as a 3MF with lib3mf: one mesh object placed by a translating build item, and,
// when `textured`, a 4 x 3 PNG texture on every face.
void write_3mf(const fs::path& file, const TriangleMesh& m, const Eigen::Vector3d& shift,
               bool textured) {
  cs::Lib3mfHandle model, object, item, writer;
  ASSERT_EQ(NMR::lib3mf_createmodel(model.out()), 0);
  ASSERT_EQ(NMR::lib3mf_model_setunit(model.get(), NMR::MODELUNIT_MILLIMETER), 0);
  DWORD texture_id = 0;
  cs::Lib3mfHandle attachment, texture;
  if (textured) {
    std::vector<unsigned char> png;
    ASSERT_TRUE(cv::imencode(".png", cv::Mat(3, 4, CV_8UC3, cv::Scalar(20, 200, 90)), png));
    char uri[] = "/3D/Texture/t.png";
    char rel[] = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture";
    ASSERT_EQ(NMR::lib3mf_model_addattachmentutf8(model.get(), uri, rel, attachment.out()), 0);
    ASSERT_EQ(NMR::lib3mf_attachment_readfrombuffer(attachment.get(), png.data(), png.size()), 0);
    ASSERT_EQ(
        NMR::lib3mf_model_addtexture2dfromattachment(model.get(), attachment.get(), texture.out()),
        0);
    ASSERT_EQ(NMR::lib3mf_texture2d_setcontenttype(texture.get(), NMR::MODELTEXTURETYPE_PNG), 0);
    ASSERT_EQ(NMR::lib3mf_resource_getresourceid(texture.get(), &texture_id), 0);
  }
  ASSERT_EQ(NMR::lib3mf_model_addmeshobject(model.get(), object.out()), 0);
  std::vector<NMR::MODELMESHVERTEX> v(static_cast<std::size_t>(m.V.rows()));
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      v[i].m_fPosition[k] = static_cast<float>(m.V(static_cast<Eigen::Index>(i), k));
  std::vector<NMR::MODELMESHTRIANGLE> t(static_cast<std::size_t>(m.F.rows()));
  std::vector<NMR::MODELMESHTEXTURE2D> uv(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      t[i].m_nIndices[k] = static_cast<DWORD>(m.F(static_cast<Eigen::Index>(i), k));
      uv[i].m_nTextureID = texture_id;
      uv[i].m_fU[k] = 0.25f * static_cast<float>(k);
      uv[i].m_fV[k] = 0.5f;
    }
  ASSERT_EQ(NMR::lib3mf_meshobject_setgeometry(object.get(), v.data(), static_cast<DWORD>(v.size()),
                                               t.data(), static_cast<DWORD>(t.size())),
            0);
  if (textured) {
    cs::Lib3mfHandle properties, fallback;
    ASSERT_EQ(NMR::lib3mf_meshobject_createpropertyhandler(object.get(), properties.out()), 0);
    ASSERT_EQ(NMR::lib3mf_propertyhandler_settexturearray(properties.get(), uv.data()), 0);
    ASSERT_EQ(NMR::lib3mf_object_createdefaultpropertyhandler(object.get(), fallback.out()), 0);
    ASSERT_EQ(NMR::lib3mf_defaultpropertyhandler_settexture(fallback.get(), texture_id, 0, 0), 0);
  }
  NMR::MODELTRANSFORM tr{};
  for (int r = 0; r < 3; ++r) {
    tr.m_fFields[r][r] = 1;
    tr.m_fFields[r][3] = static_cast<float>(shift(r));
  }
  ASSERT_EQ(NMR::lib3mf_model_addbuilditem(model.get(), object.get(), &tr, item.out()), 0);
  ASSERT_EQ(NMR::lib3mf_model_querywriter(model.get(), "3mf", writer.out()), 0);
  ASSERT_EQ(NMR::lib3mf_writer_writetofileutf8(writer.get(), file.c_str()), 0);
}

struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() /
           ("cs_checks_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

TEST(Read3mf, ReadsMillimetresTheBuildTransformAndTheTexture) {
  TempDir dir;
  const TriangleMesh m = box({0, 0, 0}, {20, 10, 5});
  write_3mf(dir.path / "box.3mf", m, {100, 50, 0}, true);
  const Read3mf r = read_3mf_mesh(dir.path / "box.3mf");
  ASSERT_EQ(r.error, "");
  EXPECT_TRUE(r.millimetres);
  EXPECT_EQ(r.build_items, 1);
  EXPECT_EQ(r.mesh_objects, 1);
  ASSERT_EQ(r.mesh.V.rows(), 8);
  ASSERT_EQ(r.mesh.F.rows(), 12);
  EXPECT_NEAR(r.mesh.V.col(0).minCoeff(), 100, 1e-5);
  EXPECT_NEAR(r.mesh.V.col(0).maxCoeff(), 120, 1e-5);
  EXPECT_NEAR(r.mesh.V.col(1).minCoeff(), 50, 1e-5);
  EXPECT_NEAR(r.mesh.V.col(2).maxCoeff(), 5, 1e-5);
  EXPECT_EQ(r.textures, 1);
  EXPECT_EQ(r.texture_width, 4);
  EXPECT_EQ(r.texture_height, 3);
  EXPECT_EQ(r.textured_face_share, 1.0);

  write_3mf(dir.path / "plain.3mf", m, {0, 0, 0}, false);
  const Read3mf plain = read_3mf_mesh(dir.path / "plain.3mf");
  ASSERT_EQ(plain.error, "");
  EXPECT_EQ(plain.textures, 0);
  EXPECT_EQ(plain.textured_face_share, 0.0);
  EXPECT_NE(read_3mf_mesh(dir.path / "missing.3mf").error, "");
}

// ---- G-code -----------------------------------------------------------------------------------

TEST(Gcode, ReadsPrusaSlicerMovesTypesWidthsAndLayers) {
  const Gcode g = parse_gcode(
      "M83\n;LAYER_CHANGE\n;Z:0.2\n;HEIGHT:0.2\nG1 Z.2 F7800\nG1 E-.8\nG1 Z.4\nG1 X10 Y10\n"
      "G1 Z.2\nG1 E.8\n;TYPE:External perimeter\n;WIDTH:0.5\nG1 X20 Y10 E.5 ; comment\n"
      "G1 X20 Y20 E.5\n;TYPE:Support material\n;WIDTH:0.35\nG1 X30 Y20 E.3\n"
      ";LAYER_CHANGE\n;Z:0.4\nM82\nG92 E0\n;TYPE:Perimeter\nG1 X30 Y30 E1.0\n"
      "G1 X40 Y30 E0.5\nG1 X50 Y30 E0.5\nG1 X60 Y30 E0.9\n");
  ASSERT_EQ(g.extrusions.size(), 5u);
  EXPECT_DOUBLE_EQ(g.first_layer_z, 0.2);
  EXPECT_EQ(g.extrusions[0].a, Eigen::Vector2d(10, 10));
  EXPECT_EQ(g.extrusions[0].b, Eigen::Vector2d(20, 10));
  EXPECT_EQ(g.extrusions[0].type, "External perimeter");
  EXPECT_DOUBLE_EQ(g.extrusions[0].width, 0.5);
  EXPECT_DOUBLE_EQ(g.extrusions[0].z, 0.2);  // the layer's z, not the hop's
  EXPECT_TRUE(g.extrusions[2].support);
  EXPECT_DOUBLE_EQ(g.extrusions[2].width, 0.35);
  EXPECT_FALSE(g.extrusions[3].support);
  EXPECT_DOUBLE_EQ(g.extrusions[3].z, 0.4);
  // Absolute E: 0.5 after 1.0 is a retraction, not an extrusion; 0.9 after 0.5 extrudes.
  EXPECT_EQ(g.extrusions[4].a, Eigen::Vector2d(50, 30));
}

// A 10 x 10 mm square at (x0, y0) filled with lines along x, `width` wide, at most `pitch`
// apart, edge to edge, up to y = up_to_y.
std::string filled_square(double x0, double y0, double pitch, double width, double up_to_y,
                          const char* type) {
  std::string out = ";TYPE:" + std::string(type) + "\n;WIDTH:" + std::to_string(width) + "\n";
  const int n = static_cast<int>(std::ceil((10 - width) / pitch)) + 1;
  for (int i = 0; i < n; ++i) {
    const double y = y0 + width / 2 + i * (10 - width) / (n - 1);
    if (y > up_to_y) break;
    out += "G1 X" + std::to_string(x0 + width / 2) + " Y" + std::to_string(y) + "\nG1 X" +
           std::to_string(x0 + 10 - width / 2) + " Y" + std::to_string(y) + " E1\n";
  }
  return out;
}

TEST(Gcode, FirstLayerCoverageOfAFilledAndAHalfFilledSquare) {
  const std::vector<Polygon2> square = {{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};
  const Gcode full =
      parse_gcode("M83\n;Z:0.2\n" + filled_square(0, 0, 0.42, 0.45, 10, "Solid infill") +
                  ";Z:0.4\n" + filled_square(0, 0, 0.42, 0.45, 10, "Solid infill"));
  const Coverage c = first_layer_coverage(full, square);
  EXPECT_NEAR(c.region_mm2, 100, 1e-9);
  EXPECT_GT(c.share, 0.97);
  const Gcode half =
      parse_gcode("M83\n;Z:0.2\n" + filled_square(0, 0, 0.42, 0.45, 5, "Solid infill") +
                  filled_square(0, 0, 0.42, 0.45, 10, "Support material"));
  const Coverage h = first_layer_coverage(half, square);
  EXPECT_NEAR(h.share, 0.5, 0.04);
  std::printf("filled square: %.1f of %.1f mm² (%.3f); half: %.3f\n", c.covered_mm2, c.region_mm2,
              c.share, h.share);
}

TEST(Gcode, SupportOverTheRegionIsFoundAndSupportBesideItIsNot) {
  const std::vector<Polygon2> foot = {{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};
  const Gcode beside = parse_gcode(
      "M83\n;Z:0.2\n;TYPE:Support material\nG1 X10.5 Y0\n"
      "G1 X10.5 Y10 E1\nG1 X-0.5 Y10 E1\n;Z:3\nG1 X5 Y5 E1\n");
  const SupportOver b = support_over_region(beside, foot, 1.0);
  EXPECT_EQ(b.moves, 0);
  EXPECT_NEAR(b.support_total_mm, 21, 1e-9);  // the move at z = 3 is above the band
  const Gcode under = parse_gcode(
      "M83\n;Z:0.2\n;TYPE:Support material interface\nG1 X-5 Y5\n"
      "G1 X15 Y5 E1\n");
  const SupportOver u = support_over_region(under, foot, 1.0);
  EXPECT_EQ(u.moves, 1);
  EXPECT_NEAR(u.length_mm, 10 - 2 * 0.2, 0.3);  // the region shrunk by 0.2 mm
}

// ---- PrusaSlicer round trips ------------------------------------------------------------------

const fs::path kProfile =
    fs::path(CS_SOURCE_DIR) / "printer_link" / "profiles" / "creatureshop_marlin_mmu5.ini";

TEST(PrusaSlicerChecks, BoxPrintsItsWholeBaseOnTheFirstLayerWithoutSupport) {
  const std::string slicer = find_prusa_slicer();
  if (slicer.empty()) GTEST_SKIP() << "prusa-slicer not installed";
  TempDir dir;
  const TriangleMesh m = box({0, 0, 0}, {20, 20, 10});
  write_3mf(dir.path / "box.3mf", m, {40, 30, 0}, true);
  const Read3mf r = read_3mf_mesh(dir.path / "box.3mf");
  ASSERT_EQ(r.error, "");
  const CommandResult info = prusa_info(slicer, dir.path / "box.3mf");
  EXPECT_NE(info.output.find("manifold = yes"), std::string::npos) << info.output;
  EXPECT_NEAR(prusa_info_value(info.output, "size_z"), 10, 1e-3) << info.output;
  const CommandResult sliced =
      prusa_slice_with_supports(slicer, dir.path / "box.3mf", kProfile, dir.path / "box.gcode");
  ASSERT_EQ(sliced.status, 0) << sliced.output;
  const Gcode g = read_gcode(dir.path / "box.gcode");
  ASSERT_EQ(g.error, "");
  EXPECT_NEAR(g.first_layer_z, 0.2, 1e-9);
  const Coverage c = first_layer_coverage(g, contact_triangles(r.mesh));
  EXPECT_NEAR(c.region_mm2, 400, 1e-3);
  EXPECT_GT(c.share, 0.95) << c.covered_mm2 << " of " << c.region_mm2;  // it lies where it was
  const SupportOver s = support_over_region(g, low_underside(r.mesh, 1.0), 1.2);
  EXPECT_EQ(s.moves, 0);
  EXPECT_EQ(support_over_region(g, contact_triangles(r.mesh), 1.2).moves, 0);
  std::printf("sliced box: first layer %.1f of %.1f mm² (%.3f), support under base %.1f mm\n",
              c.covered_mm2, c.region_mm2, c.share, s.length_mm);
}

TEST(PrusaSlicerChecks, AFootHoveringOneMillimetreGetsSupportThatTheCheckFinds) {
  const std::string slicer = find_prusa_slicer();
  if (slicer.empty()) GTEST_SKIP() << "prusa-slicer not installed";
  TempDir dir;
  const TriangleMesh m = join(box({0, 0, 0}, {20, 20, 10}), box({30, 0, 1}, {40, 10, 10}));
  write_3mf(dir.path / "feet.3mf", m, {40, 30, 0}, false);
  const Read3mf r = read_3mf_mesh(dir.path / "feet.3mf");
  ASSERT_EQ(r.error, "");
  const CommandResult sliced =
      prusa_slice_with_supports(slicer, dir.path / "feet.3mf", kProfile, dir.path / "feet.gcode");
  ASSERT_EQ(sliced.status, 0) << sliced.output;
  const Gcode g = read_gcode(dir.path / "feet.gcode");
  ASSERT_EQ(g.error, "");
  const SupportOver s = support_over_region(g, hovering_underside(r.mesh, 1.5), 1.7);
  EXPECT_GT(s.moves, 0);
  EXPECT_GT(s.length_mm, 10);
  EXPECT_GE(s.first_at.x(), 70);  // under the hovering foot at x 70..80
  const std::vector<Polygon2> hovering = {{{70, 30}, {80, 30}, {80, 40}, {70, 40}}};
  EXPECT_LT(first_layer_coverage(g, hovering).share, 0.02);
  EXPECT_GT(first_layer_coverage(g, contact_triangles(r.mesh)).share, 0.95);
  std::printf("hovering foot: %d support moves, %.1f mm of support under it\n", s.moves,
              s.length_mm);
}

// A rounded foot cut flat only 0.5 mm deep overhangs right above the plate: PrusaSlicer
// supports its rim (beside the contact, not under it, and not under a hovering foot). Cut 2.5 mm
// deep (its rim 46 degrees from horizontal), it needs none.
TEST(PrusaSlicerChecks, AShallowCutOfARoundFootNeedsSupportAtItsRim) {
  const std::string slicer = find_prusa_slicer();
  if (slicer.empty()) GTEST_SKIP() << "prusa-slicer not installed";
  TempDir dir;
  for (const double depth : {0.5, 2.5}) {
    const TriangleMesh m = cut_sphere(8, depth);
    ASSERT_GT(mass_properties(m).volume_mm3, 0);
    write_3mf(dir.path / "foot.3mf", m, {100, 100, 0}, false);
    const Read3mf r = read_3mf_mesh(dir.path / "foot.3mf");
    ASSERT_EQ(r.error, "");
    const CommandResult sliced =
        prusa_slice_with_supports(slicer, dir.path / "foot.3mf", kProfile, dir.path / "f.gcode");
    ASSERT_EQ(sliced.status, 0) << sliced.output;
    const Gcode g = read_gcode(dir.path / "f.gcode");
    const SupportOver s = support_over_region(g, low_underside(r.mesh, 1.0), 1.2);
    const Coverage c = first_layer_coverage(g, contact_triangles(r.mesh));
    EXPECT_GT(c.share, 0.95) << depth;
    EXPECT_EQ(support_over_region(g, contact_triangles(r.mesh), 1.2).moves, 0) << depth;
    EXPECT_TRUE(hovering_underside(r.mesh, 1.0).empty()) << depth;
    if (depth < 1)
      EXPECT_GT(s.length_mm, 5) << depth;
    else
      EXPECT_EQ(s.moves, 0) << depth;
    std::printf(
        "r 8 foot cut %.1f mm deep: contact %.1f mm², first layer %.3f, support at its rim "
        "%.1f mm\n",
        depth, c.region_mm2, c.share, s.length_mm);
  }
}

}  // namespace
}  // namespace cs::printcheck
