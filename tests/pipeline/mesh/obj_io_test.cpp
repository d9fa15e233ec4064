#include "pipeline/io/obj_io.h"
#include "pipeline/io/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>

namespace cs {
namespace {

namespace fs = std::filesystem;

TEST(ObjIo, WritesObjectsAndReadsThemBackMerged) {
  TriMesh tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0.25;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  const fs::path dir = fs::temp_directory_path() / ("cs_obj_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    const auto w =
        write_file_atomically(dir / "a.obj", obj_text({{"first", tri}, {"second", tri}}));
    ASSERT_TRUE(w) << w.error().message;
  }
  const PipelineExpected<ObjMesh> read = read_obj(dir / "a.obj");
  ASSERT_TRUE(read.has_value()) << read.error().message;
  const ObjMesh& r = *read;
  EXPECT_EQ(r.objects, 2);
  ASSERT_EQ(r.mesh.V.rows(), 6);
  ASSERT_EQ(r.mesh.F.rows(), 2);
  EXPECT_EQ(r.mesh.F(1, 0), 3);
  EXPECT_NEAR(r.mesh.V(5, 2), 0.25, 1e-9);
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "a.obj");
  fs::remove_all(dir);
}

TEST(ObjIo, ReportsBrokenFilesInsteadOfCrashing) {
  const fs::path file =
      fs::temp_directory_path() / ("cs_obj_bad_" + std::to_string(::getpid()) + ".obj");
  std::ofstream(file) << "v 0 0 0\nv 1 0 0\nf 1 2 9\n";
  EXPECT_NE(read_obj(file).error().message.find("out of range"), std::string::npos);
  std::ofstream(file) << "v 0 zero 0\n";
  EXPECT_NE(read_obj(file).error().message.find("bad vertex"), std::string::npos);
  EXPECT_EQ(read_obj(file).error().code, PipelineErrc::kFormat);
  fs::remove(file);
  const PipelineExpected<ObjMesh> missing = read_obj(file);
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, PipelineErrc::kIo);
}

TEST(AtomicFile, FailureLeavesNoFileBehind) {
  EXPECT_FALSE(write_file_atomically("/nonexistent-dir/x.txt", "data"));
  EXPECT_FALSE(fs::exists("/nonexistent-dir/x.txt"));
}

}  // namespace
}  // namespace cs
