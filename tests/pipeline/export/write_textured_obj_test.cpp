#include "pipeline/export/write_textured_obj.h"

#include "export_test_util.h"
#include "pipeline/io/obj_io.h"
#include "textured_test_mesh.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace cs {
namespace {

namespace fs = std::filesystem;

// The message of a failed write, or "" when it succeeded.
std::string failure_message(const PipelineExpected<void>& written) {
  return written ? std::string() : written.error().message;
}

TEST(WriteTexturedObj, RoundTripsPositionsCornersUvsAndTexture) {
  const TexturedMesh m = testing::textured_ellipsoid();
  const fs::path dir = testing::fresh_output_dir("obj_round_trip");
  {
    const auto w = write_textured_obj(m, {}, dir / "creature.obj");
    ASSERT_TRUE(w) << w.error().message;
  }
  EXPECT_EQ(testing::count_files(dir), 3);  // no temporary left behind
  ASSERT_TRUE(fs::exists(dir / "creature.mtl"));
  ASSERT_TRUE(fs::exists(dir / "creature_texture.png"));

  const PipelineExpected<ObjMesh> read = read_obj(dir / "creature.obj");
  ASSERT_TRUE(read.has_value()) << read.error().message;
  const ObjMesh& r = *read;
  EXPECT_EQ(r.mtllib, "creature.mtl");
  ASSERT_EQ(r.mesh.V.rows(), m.mesh.V.rows());
  ASSERT_EQ(r.mesh.F.rows(), m.mesh.F.rows());
  EXPECT_EQ((r.mesh.V - m.mesh.V).cwiseAbs().maxCoeff(), 0.0);  // round-trip digits
  EXPECT_TRUE(r.mesh.F == m.mesh.F);
  ASSERT_EQ(r.uv.rows(), m.uv.rows());
  EXPECT_LE((r.uv - m.uv).cwiseAbs().maxCoeff(), 5e-8);  // %.7f
  ASSERT_EQ(r.face_uv.rows(), m.face_uv.rows());
  EXPECT_TRUE(r.face_uv == m.face_uv);
  // The seam: some vertex is used with u = 0 and with u = 1 by different faces.
  bool seam = false;
  for (int f = 0; f < r.mesh.F.rows() && !seam; ++f)
    for (int k = 0; k < 3; ++k)
      if (r.uv(r.face_uv(f, k), 0) == 1.0) seam = true;
  EXPECT_TRUE(seam);

  const std::string mtl = testing::read_bytes(dir / "creature.mtl");
  EXPECT_NE(mtl.find("newmtl creature\n"), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd creature_texture.png\n"), std::string::npos);
  EXPECT_NE(testing::read_bytes(dir / "creature.obj").find("usemtl creature\n"), std::string::npos);
  const cv::Mat png = cv::imread((dir / "creature_texture.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(png.size(), m.texture.size());
  EXPECT_EQ(cv::norm(png, m.texture, cv::NORM_INF), 0.0);  // lossless, BGR kept
  fs::remove_all(dir);
}

TEST(WriteTexturedObj, OptionalNormalsPointOutward) {
  const TexturedMesh m = testing::textured_ellipsoid();
  const fs::path dir = testing::fresh_output_dir("obj_normals");
  WriteTexturedObjOptions options;
  options.normals = true;
  {
    const auto w = write_textured_obj(m, options, dir / "creature.obj");
    ASSERT_TRUE(w) << w.error().message;
  }
  const std::string text = testing::read_bytes(dir / "creature.obj");
  std::istringstream in(text);
  std::string line;
  int vn = 0, outward = 0;
  const Eigen::RowVector3d centre(300, 400, 10);
  while (std::getline(in, line)) {
    if (line.rfind("vn ", 0) != 0) continue;
    Eigen::Vector3d n;
    std::istringstream(line.substr(3)) >> n.x() >> n.y() >> n.z();
    EXPECT_NEAR(n.norm(), 1.0, 1e-4);
    outward += (n.dot((m.mesh.V.row(vn) - centre).transpose()) > 0);
    ++vn;
  }
  EXPECT_EQ(vn, m.mesh.V.rows());
  EXPECT_EQ(outward, vn);
  EXPECT_NE(text.find("f 1/1/1 "), std::string::npos);
  const PipelineExpected<ObjMesh> read = read_obj(dir / "creature.obj");
  ASSERT_TRUE(read.has_value()) << read.error().message;
  const ObjMesh& r = *read;
  EXPECT_TRUE(r.face_uv == m.face_uv);
  fs::remove_all(dir);
}

TEST(WriteTexturedObj, BadMeshIsRefusedAndNothingIsWritten) {
  const fs::path dir = testing::fresh_output_dir("obj_bad");
  TexturedMesh m = testing::textured_ellipsoid();
  m.face_uv(3, 1) = static_cast<int>(m.uv.rows());  // one past the end
  EXPECT_NE(failure_message(write_textured_obj(m, {}, dir / "creature.obj")).find("face_uv index"),
            std::string::npos);
  m = testing::textured_ellipsoid();
  m.texture = cv::Mat();
  EXPECT_NE(
      failure_message(write_textured_obj(m, {}, dir / "creature.obj")).find("texture is empty"),
      std::string::npos);
  m = testing::textured_ellipsoid();
  m.face_uv.resize(0, 3);
  EXPECT_FALSE(write_textured_obj(m, {}, dir / "creature.obj"));
  EXPECT_EQ(testing::count_files(dir), 0);
  // The OBJ itself cannot be written (a folder is in its place): its MTL and PNG go too.
  fs::create_directories(dir / "creature.obj");
  EXPECT_FALSE(write_textured_obj(testing::textured_ellipsoid(), {}, dir / "creature.obj"));
  EXPECT_FALSE(fs::exists(dir / "creature.mtl"));
  EXPECT_FALSE(fs::exists(dir / "creature_texture.png"));
  EXPECT_EQ(testing::count_files(dir), 1);  // only the folder that was in the way
  // A folder that does not exist: an error, not an exception.
  EXPECT_FALSE(
      write_textured_obj(testing::textured_ellipsoid(), {}, dir / "missing" / "creature.obj"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cs
