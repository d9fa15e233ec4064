#include "pipeline/export/write_3mf.h"

#include "export_test_util.h"
#include "pipeline/export/lib3mf_handle.h"
#include "textured_test_mesh.h"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <vector>

namespace cs {
namespace {

namespace fs = std::filesystem;

// The message of a failed write, or "" when it succeeded.
std::string failure_message(const PipelineExpected<void>& written) {
  return written ? std::string() : written.error().message;
}

// What lib3mf reads back from a package.
struct Read3mf {
  DWORD unit = 0;
  std::vector<NMR::MODELMESHVERTEX> vertices;
  std::vector<NMR::MODELMESHTRIANGLE> triangles;
  std::vector<NMR::MODELMESHTEXTURE2D> tex_coords;
  std::vector<NMR::eModelPropertyType> property_types;
  DWORD texture_id = 0;
  std::vector<BYTE> texture_bytes;
  int mesh_objects = 0;
  int textures = 0;
};

Read3mf read_3mf(const fs::path& file) {
  Read3mf out;
  Lib3mfHandle model, reader;
  EXPECT_EQ(NMR::lib3mf_createmodel(model.out()), 0);
  EXPECT_EQ(NMR::lib3mf_model_queryreader(model.get(), "3mf", reader.out()), 0);
  EXPECT_EQ(NMR::lib3mf_reader_readfromfileutf8(reader.get(), file.c_str()), 0);
  EXPECT_EQ(NMR::lib3mf_model_getunit(model.get(), &out.unit), 0);
  Lib3mfHandle meshes;
  EXPECT_EQ(NMR::lib3mf_model_getmeshobjects(model.get(), meshes.out()), 0);
  BOOL has = false;
  while (NMR::lib3mf_resourceiterator_movenext(meshes.get(), &has) == 0 && has) {
    ++out.mesh_objects;
    Lib3mfHandle mesh;
    EXPECT_EQ(NMR::lib3mf_resourceiterator_getcurrent(meshes.get(), mesh.out()), 0);
    DWORD nv = 0, nt = 0;
    NMR::lib3mf_meshobject_getvertexcount(mesh.get(), &nv);
    NMR::lib3mf_meshobject_gettrianglecount(mesh.get(), &nt);
    out.vertices.resize(nv);
    out.triangles.resize(nt);
    out.tex_coords.resize(nt);
    out.property_types.resize(nt);
    EXPECT_EQ(NMR::lib3mf_meshobject_getvertices(mesh.get(), out.vertices.data(), nv, nullptr), 0);
    EXPECT_EQ(
        NMR::lib3mf_meshobject_gettriangleindices(mesh.get(), out.triangles.data(), nt, nullptr),
        0);
    Lib3mfHandle properties;
    EXPECT_EQ(NMR::lib3mf_meshobject_createpropertyhandler(mesh.get(), properties.out()), 0);
    EXPECT_EQ(NMR::lib3mf_propertyhandler_gettexturearray(properties.get(), out.tex_coords.data()),
              0);
    for (DWORD t = 0; t < nt; ++t)
      NMR::lib3mf_propertyhandler_getpropertytype(properties.get(), t, &out.property_types[t]);
  }
  Lib3mfHandle textures;
  EXPECT_EQ(NMR::lib3mf_model_get2dtextures(model.get(), textures.out()), 0);
  while (NMR::lib3mf_resourceiterator_movenext(textures.get(), &has) == 0 && has) {
    ++out.textures;
    Lib3mfHandle texture, attachment;
    EXPECT_EQ(NMR::lib3mf_resourceiterator_getcurrent(textures.get(), texture.out()), 0);
    NMR::lib3mf_resource_getresourceid(texture.get(), &out.texture_id);
    EXPECT_EQ(NMR::lib3mf_texture2d_getattachment(texture.get(), attachment.out()), 0);
    ULONG64 size = 0;
    EXPECT_EQ(NMR::lib3mf_attachment_getstreamsize(attachment.get(), &size), 0);
    out.texture_bytes.resize(size);
    EXPECT_EQ(
        NMR::lib3mf_attachment_writetobuffer(attachment.get(), out.texture_bytes.data(), size), 0);
  }
  return out;
}

TEST(Write3mf, LibReadsBackMillimetresTransformUvsAndTheSameImage) {
  const TexturedMesh m = testing::in_print_frame(testing::textured_ellipsoid(), 80.0);
  const fs::path dir = testing::fresh_output_dir("3mf_round_trip");
  {
    const auto w = write_3mf(m, {}, dir / "creature.3mf");
    ASSERT_TRUE(w) << w.error().message;
  }
  EXPECT_EQ(testing::count_files(dir), 1);

  const Read3mf r = read_3mf(dir / "creature.3mf");
  EXPECT_EQ(r.unit, static_cast<DWORD>(NMR::MODELUNIT_MILLIMETER));
  EXPECT_EQ(r.mesh_objects, 1);
  ASSERT_EQ(r.vertices.size(), static_cast<size_t>(m.mesh.V.rows()));
  ASSERT_EQ(r.triangles.size(), static_cast<size_t>(m.num_faces()));
  const Eigen::MatrixX3d& P = m.mesh.V;
  double max_pos_err = 0, max_uv_err = 0, min_z = 1e9, max_z = -1e9;
  for (size_t v = 0; v < r.vertices.size(); ++v) {
    for (int k = 0; k < 3; ++k)
      max_pos_err =
          std::max(max_pos_err, std::abs(r.vertices[v].m_fPosition[k] - P(static_cast<int>(v), k)));
    min_z = std::min<double>(min_z, r.vertices[v].m_fPosition[2]);
    max_z = std::max<double>(max_z, r.vertices[v].m_fPosition[2]);
  }
  EXPECT_LE(max_pos_err, 2e-5);  // float32 at ~200 mm
  EXPECT_NEAR(min_z, 0.0, 1e-5);
  EXPECT_NEAR(max_z, 80.0, 1e-5);
  bool all_textured = true;
  for (int f = 0; f < m.num_faces(); ++f) {
    all_textured &= r.property_types[f] == NMR::MODELPROPERTYTYPE_TEXCOORD2D;
    EXPECT_EQ(r.tex_coords[f].m_nTextureID, r.texture_id);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(r.triangles[f].m_nIndices[k], static_cast<DWORD>(m.mesh.F(f, k)));
      max_uv_err =
          std::max(max_uv_err, std::abs(r.tex_coords[f].m_fU[k] - m.uv(m.face_uv(f, k), 0)));
      max_uv_err =
          std::max(max_uv_err, std::abs(r.tex_coords[f].m_fV[k] - m.uv(m.face_uv(f, k), 1)));
    }
  }
  EXPECT_TRUE(all_textured);
  EXPECT_LE(max_uv_err, 1e-6);

  ASSERT_EQ(r.textures, 1);
  std::vector<unsigned char> expected_png;
  ASSERT_TRUE(cv::imencode(".png", m.texture, expected_png));
  EXPECT_TRUE(std::vector<unsigned char>(r.texture_bytes.begin(), r.texture_bytes.end()) ==
              expected_png);
  const cv::Mat decoded = cv::imdecode(r.texture_bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.size(), m.texture.size());
  EXPECT_EQ(cv::norm(decoded, m.texture, cv::NORM_INF), 0.0);
  fs::remove_all(dir);
}

TEST(Write3mf, PrusaSlicerSeesAManifoldSolidOfThePrintHeight) {
  const std::string slicer = CS_PRUSA_SLICER;
  ASSERT_FALSE(slicer.empty()) << "prusa-slicer not found (scripts/install-deps.sh installs it)";
  const TexturedMesh m = testing::in_print_frame(testing::textured_ellipsoid(), 64.0);
  const fs::path dir = testing::fresh_output_dir("3mf_prusa");
  {
    const auto w = write_3mf(m, {}, dir / "creature.3mf");
    ASSERT_TRUE(w) << w.error().message;
  }
  const std::string info = testing::prusa_slicer_info(dir / "creature.3mf");
  EXPECT_NE(info.find("manifold = yes"), std::string::npos) << info;
  EXPECT_NEAR(testing::prusa_info_value(info, "size_z"), 64.0, 0.01) << info;
  const double s = 64.0 / 200.0;  // ellipsoid: 120 x 200 x 80 px
  EXPECT_NEAR(testing::prusa_info_value(info, "size_x"), 120.0 * s, 0.05) << info;
  EXPECT_NEAR(testing::prusa_info_value(info, "size_y"), 80.0 * s, 0.05) << info;
  EXPECT_NEAR(testing::prusa_info_value(info, "number_of_facets"), m.num_faces(), 0.5) << info;
  fs::remove_all(dir);
}

TEST(Write3mf, BadInputIsRefusedAndNothingIsWritten) {
  const fs::path dir = testing::fresh_output_dir("3mf_bad");
  TexturedMesh m = testing::textured_ellipsoid();
  m.mesh.F(0, 0) = -1;
  EXPECT_NE(failure_message(write_3mf(m, {}, dir / "creature.3mf")).find("face index"),
            std::string::npos);
  m = testing::textured_ellipsoid();
  m.mesh.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(failure_message(write_3mf(m, {}, dir / "creature.3mf")).find("non-finite"),
            std::string::npos);
  m = testing::textured_ellipsoid();
  EXPECT_EQ(testing::count_files(dir), 0);
  EXPECT_FALSE(write_3mf(m, {}, dir / "no" / "creature.3mf"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cs
