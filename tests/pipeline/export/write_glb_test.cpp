#include "pipeline/export/write_glb.h"

#include "export_test_util.h"
#include "textured_test_mesh.h"

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>

namespace cs {
namespace {

namespace fs = std::filesystem;

// The message of a failed write, or "" when it succeeded.
std::string failure_message(const PipelineExpected<void>& written) {
  return written ? std::string() : written.error().message;
}
using nlohmann::json;

struct Glb {
  json gltf;
  std::string bin;
  std::string error;
};

std::uint32_t u32(const std::string& s, size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

// Splits a glTF-binary file into its JSON and BIN chunks (glTF 2.0, section 4.4).
Glb parse_glb(const std::string& bytes) {
  Glb g;
  if (bytes.size() < 20 || u32(bytes, 0) != 0x46546C67u || u32(bytes, 4) != 2 ||
      u32(bytes, 8) != bytes.size()) {
    g.error = "bad GLB header";
    return g;
  }
  const std::uint32_t json_len = u32(bytes, 12);
  if (u32(bytes, 16) != 0x4E4F534Au || 20 + json_len > bytes.size()) {
    g.error = "bad JSON chunk";
    return g;
  }
  g.gltf = json::parse(bytes.substr(20, json_len), nullptr, false);
  const size_t bin_at = 20 + json_len;
  if (bin_at + 8 <= bytes.size() && u32(bytes, bin_at + 4) == 0x004E4942u)
    g.bin = bytes.substr(bin_at + 8, u32(bytes, bin_at));
  return g;
}

std::string buffer_view_bytes(const Glb& g, int view) {
  const json& bv = g.gltf["bufferViews"][view];
  return g.bin.substr(bv.value("byteOffset", 0), bv["byteLength"].get<size_t>());
}

class WriteGlbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = testing::in_print_frame(testing::textured_ellipsoid(), 80.0);
    dir_ = testing::fresh_output_dir("glb");
    {
      const auto w = write_glb(mesh_, options_, dir_ / "creature.glb");
      ASSERT_TRUE(w) << w.error().message;
    }
    glb_ = parse_glb(testing::read_bytes(dir_ / "creature.glb"));
    ASSERT_EQ(glb_.error, "");
    ASSERT_FALSE(glb_.gltf.is_discarded());
  }
  void TearDown() override { fs::remove_all(dir_); }

  TexturedMesh mesh_;
  WriteGlbOptions options_;
  fs::path dir_;
  Glb glb_;
};

TEST_F(WriteGlbTest, DeclaresDracoAndEmbedsTheSamePng) {
  EXPECT_EQ(testing::count_files(dir_), 1);
  const json& g = glb_.gltf;
  EXPECT_EQ(g["asset"]["version"], "2.0");
  const auto has = [](const json& list, const char* name) {
    return list.is_array() && std::find(list.begin(), list.end(), name) != list.end();
  };
  EXPECT_TRUE(has(g["extensionsUsed"], "KHR_draco_mesh_compression"));
  EXPECT_TRUE(has(g["extensionsRequired"], "KHR_draco_mesh_compression"));
  ASSERT_EQ(g["meshes"].size(), 1u);
  ASSERT_EQ(g["meshes"][0]["primitives"].size(), 1u);
  const json& prim = g["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim["extensions"].contains("KHR_draco_mesh_compression"));
  EXPECT_EQ(g["accessors"][prim["indices"].get<int>()]["count"], 3 * mesh_.num_faces());

  // Base colour texture -> image -> embedded PNG, the same bytes as our encoder makes.
  const int material = prim["material"];
  const int texture = g["materials"][material]["pbrMetallicRoughness"]["baseColorTexture"]["index"];
  const json& image = g["images"][g["textures"][texture]["source"].get<int>()];
  EXPECT_EQ(image["mimeType"], "image/png");
  ASSERT_TRUE(image.contains("bufferView"));
  const std::string png = buffer_view_bytes(glb_, image["bufferView"]);
  std::vector<unsigned char> expected;
  ASSERT_TRUE(cv::imencode(".png", mesh_.texture, expected));
  // Draco pads each bufferView to 4 bytes (zeros after IEND, which PNG readers ignore).
  ASSERT_GE(png.size(), expected.size());
  EXPECT_LT(png.size() - expected.size(), 4u);
  EXPECT_TRUE(png.substr(0, expected.size()) == std::string(expected.begin(), expected.end()))
      << png.size() << " bytes embedded, " << expected.size() << " encoded here";
  EXPECT_EQ(png.find_first_not_of('\0', expected.size()), std::string::npos);
  const cv::Mat decoded =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.size(), mesh_.texture.size());
  EXPECT_EQ(cv::norm(decoded, mesh_.texture, cv::NORM_INF), 0.0);

  // Metres, Y up, the print's size: 80 mm tall from y = 0, centred in x and z.
  const json& pos = g["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_NEAR(pos["min"][1].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(pos["max"][1].get<double>(), 0.080, 1e-5);
  EXPECT_NEAR(pos["max"][0].get<double>() + pos["min"][0].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(pos["max"][2].get<double>() + pos["min"][2].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(pos["max"][0].get<double>() - pos["min"][0].get<double>(), 0.048, 1e-5);
  EXPECT_NEAR(pos["max"][2].get<double>() - pos["min"][2].get<double>(), 0.032, 1e-5);
}

TEST_F(WriteGlbTest, DracoDataDecodesToTheMeshWithinQuantisation) {
  const json& ext =
      glb_.gltf["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"];
  const std::string data = buffer_view_bytes(glb_, ext["bufferView"]);
  draco::DecoderBuffer buffer;
  buffer.Init(data.data(), data.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  const std::unique_ptr<draco::Mesh> dm = std::move(decoded).value();
  ASSERT_EQ(dm->num_faces(), static_cast<uint32_t>(mesh_.num_faces()));
  const draco::PointAttribute* pos = dm->GetAttributeByUniqueId(ext["attributes"]["POSITION"]);
  const draco::PointAttribute* tex = dm->GetAttributeByUniqueId(ext["attributes"]["TEXCOORD_0"]);
  ASSERT_NE(pos, nullptr);
  ASSERT_NE(tex, nullptr);

  // Expected values in the glTF frame; glTF's v runs down the image.
  const Eigen::MatrixX3d G = glb_positions(mesh_.mesh.V);
  const double extent = (G.colwise().maxCoeff() - G.colwise().minCoeff()).maxCoeff();
  // Draco's quantisation step over the largest extent; values land within half a step.
  const double pos_tol = extent / ((1 << options_.position_bits) - 1);
  const double uv_tol = 1.0 / ((1 << options_.tex_coord_bits) - 1);

  std::map<std::array<int, 3>, int> face_of;  // rotated so the smallest index comes first
  const auto canonical = [](std::array<int, 3> t) {
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
    return t;
  };
  for (int f = 0; f < mesh_.num_faces(); ++f)
    face_of[canonical({mesh_.mesh.F(f, 0), mesh_.mesh.F(f, 1), mesh_.mesh.F(f, 2)})] = f;

  std::vector<int> matched(static_cast<size_t>(mesh_.num_faces()), 0);
  double max_pos_err = 0, max_uv_err = 0;
  for (draco::FaceIndex fi(0); fi < dm->num_faces(); ++fi) {
    const auto& face = dm->face(fi);
    std::array<int, 3> verts{};
    std::array<Eigen::Vector2d, 3> uvs;
    for (int k = 0; k < 3; ++k) {
      std::array<float, 3> p{};
      std::array<float, 2> t{};
      pos->GetMappedValue(face[k], p.data());
      tex->GetMappedValue(face[k], t.data());
      const Eigen::RowVector3d pd(p[0], p[1], p[2]);
      Eigen::Index nearest = 0;
      const double d = std::sqrt((G.rowwise() - pd).rowwise().squaredNorm().minCoeff(&nearest));
      max_pos_err = std::max(max_pos_err, d);
      verts[k] = static_cast<int>(nearest);
      uvs[k] = Eigen::Vector2d(t[0], t[1]);
    }
    // Rotate corners the same way as the key, then look the face up.
    std::array<int, 3> order{0, 1, 2};
    while (verts[order[0]] > verts[order[1]] || verts[order[0]] > verts[order[2]])
      order = {order[1], order[2], order[0]};
    const auto it = face_of.find({verts[order[0]], verts[order[1]], verts[order[2]]});
    ASSERT_NE(it, face_of.end()) << "decoded face " << fi.value() << " is not in the mesh";
    const int f = it->second;
    ++matched[static_cast<size_t>(f)];
    for (int k = 0; k < 3; ++k) {
      int corner = 0;
      while (mesh_.mesh.F(f, corner) != verts[k]) ++corner;
      const Eigen::Vector2d uv = mesh_.uv.row(mesh_.face_uv(f, corner));
      const Eigen::Vector2d expected(uv.x(), 1.0 - uv.y());
      max_uv_err = std::max(max_uv_err, (uvs[k] - expected).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_EQ(std::count(matched.begin(), matched.end(), 1), mesh_.num_faces());
  EXPECT_LE(max_pos_err, pos_tol) << "step " << pos_tol;
  EXPECT_LE(max_uv_err, uv_tol) << "step " << uv_tol;
  // Quantisation is real and small: 80 mm / 16383 ~ 5 micrometres.
  EXPECT_LT(pos_tol, 6e-6);
}

TEST_F(WriteGlbTest, KhronosValidatorReportsNoErrors) {
  const std::string node = CS_NODE;
  ASSERT_FALSE(node.empty()) << "node (20) not found; scripts/install-deps.sh lists it";
  const testing::CommandResult result = testing::validate_gltf(dir_ / "creature.glb");
  const std::string& out = result.output;
  const int status = result.status;
  const json report = json::parse(out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << out;
  EXPECT_EQ(report["errors"], 0) << out;
  EXPECT_EQ(report["warnings"], 0) << out;
  EXPECT_EQ(status, 0) << out;
}

TEST(WriteGlb, BadInputIsRefusedAndNothingIsWritten) {
  const fs::path dir = testing::fresh_output_dir("glb_bad");
  TexturedMesh m = testing::textured_ellipsoid();
  m.uv(0, 0) = std::nan("");
  EXPECT_NE(failure_message(write_glb(m, {}, dir / "creature.glb")).find("not finite"),
            std::string::npos);
  m = testing::textured_ellipsoid();
  WriteGlbOptions options;
  options.position_bits = 0;
  EXPECT_FALSE(write_glb(m, options, dir / "creature.glb"));
  EXPECT_EQ(testing::count_files(dir), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cs
