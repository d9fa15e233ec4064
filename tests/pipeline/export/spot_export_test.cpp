// The exporters on a real textured model: Keenan Crane's Spot (CC0, shared/testdata/spot), read
// with the project's OBJ reader, then checked by the same consumers as the generated solid.
#include "export_test_util.h"
#include "pipeline/export/write_3mf.h"
#include "pipeline/export/write_glb.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/io/obj_io.h"

#include <gtest/gtest.h>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace cs {
namespace {

namespace fs = std::filesystem;

TEST(SpotExport, AllThreeFilesPassTheirConsumers) {
  // The shared test data lives outside the repository (CS_TESTDATA_DIR overrides the place).
  const char* env = std::getenv("CS_TESTDATA_DIR");
  const fs::path source = fs::path(env != nullptr ? env : "/work/shared/testdata") / "spot";
  if (!fs::exists(source / "spot.obj")) GTEST_SKIP() << source << " is not on this machine";
  const PipelineExpected<ObjMesh> read = read_obj(source / "spot.obj");
  ASSERT_TRUE(read.has_value()) << read.error().message;
  const ObjMesh& obj = *read;
  ASSERT_EQ(obj.face_uv.rows(), obj.mesh.F.rows());
  TexturedMesh m;
  m.mesh = obj.mesh;
  m.uv = obj.uv;
  m.face_uv = obj.face_uv;
  m.texture = cv::imread((source / "spot_texture.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(m.texture.empty());

  const fs::path dir = testing::fresh_output_dir("spot");
  {
    const auto w = write_textured_obj(m, {}, dir / "creature.obj");
    ASSERT_TRUE(w) << w.error().message;
  }
  const TexturedMesh toy = testing::in_print_frame(m, 50.0);
  {
    const auto w = write_3mf(toy, {}, dir / "creature.3mf");
    ASSERT_TRUE(w) << w.error().message;
  }
  {
    const auto w = write_glb(toy, {}, dir / "creature.glb");
    ASSERT_TRUE(w) << w.error().message;
  }

  const PipelineExpected<ObjMesh> read_back = read_obj(dir / "creature.obj");
  ASSERT_TRUE(read_back.has_value()) << read_back.error().message;
  const ObjMesh& back = *read_back;
  EXPECT_TRUE(back.face_uv == m.face_uv);
  EXPECT_LE((back.uv - m.uv).cwiseAbs().maxCoeff(), 5e-8);

  const std::string info = testing::prusa_slicer_info(dir / "creature.3mf");
  EXPECT_NE(info.find("manifold = yes"), std::string::npos) << info;
  EXPECT_NEAR(testing::prusa_info_value(info, "size_z"), 50.0, 0.01) << info;
  EXPECT_NEAR(testing::prusa_info_value(info, "number_of_facets"), m.num_faces(), 0.5) << info;

  const testing::CommandResult validation = testing::validate_gltf(dir / "creature.glb");
  const nlohmann::json report = nlohmann::json::parse(validation.output, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << validation.output;
  EXPECT_EQ(report["errors"], 0) << validation.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cs
