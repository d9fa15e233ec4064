// `creatureshop build` as a black box (contract cli.md): exit codes, error lines, outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path kBinary = fs::path(CS_BINARY_DIR) / "bin" / "creatureshop";
const fs::path kExample = fs::path(CS_SOURCE_DIR) / "examples" / "pig";

struct CliRun {
  int status = -1;
  std::string err;
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class BuildCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("cs_build_cli_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  CliRun run(const std::string& args) {
    const fs::path err = dir / "stderr.txt";
    const std::string cmd = kBinary.string() + " build " + args + " --quiet 2> " + err.string();
    const int raw = std::system(cmd.c_str());
    CliRun r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    r.err = read(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
  std::string image() const { return (kExample / "drawing.png").string(); }

  fs::path dir;
};

const char* kOnePart = R"({"format": "creatureshop.annotations", "version": 1,
  "image": {"width": 564, "height": 352},
  "parts": [{"name": "body", "outline": [[100, 100], [400, 90], [450, 250], [120, 260]],
             "symmetry": {"direction": [1, 0.2], "angle_deg": 35}}]})";

TEST_F(BuildCli, BundledExampleWritesEveryOutputAndAMeasuredReport) {
  const CliRun r =
      run("--image " + image() + " --annotations " + (kExample / "annotations.json").string() +
          " --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"creature.obj", "creature.mtl", "creature_texture.png", "creature.3mf",
                           "creature.glb", "preview.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_EQ(report["format"], "creatureshop.report");
  EXPECT_EQ(report["version"], 1);
  EXPECT_TRUE(report["mesh"]["closed"].get<bool>());
  EXPECT_TRUE(report["mesh"]["manifold"].get<bool>());
  // The parts are joined into one solid.
  EXPECT_EQ(report["mesh"]["components"].get<int>(), 1);
  EXPECT_EQ(report["mesh"]["objects"].get<int>(), 1);
  EXPECT_EQ(report["mesh"]["self_intersections"].get<int>(), 0);
  EXPECT_GT(report["mesh"]["volume"].get<double>(), 0);
  ASSERT_TRUE(report["texture"].is_object());
  EXPECT_GT(report["texture"]["width"].get<int>(), 0);
  EXPECT_LE(report["texture"]["width"].get<int>(), 2048);
  EXPECT_LE(report["texture"]["height"].get<int>(), 2048);
  EXPECT_DOUBLE_EQ(report["texture"]["density"].get<double>(), 1.0);  // the pig's crop fits
  for (const auto& part : report["parts"]) {
    const auto& n = part["plane"]["normal"];
    const double len = std::hypot(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
    EXPECT_NEAR(len, 1.0, 1e-9);
    EXPECT_GE(n[2].get<double>(), 0.0);
    EXPECT_EQ(part["mesh"]["self_intersections"].get<int>(), 0) << part["name"];
    EXPECT_TRUE(part["mesh"]["closed"].get<bool>());
  }
  for (const char* stage : {"load", "model", "texture", "assemble", "export", "total"})
    EXPECT_TRUE(report["timings_ms"].contains(stage)) << stage;
  // Inpainting says how it voted and what each phase took, within the stage's own time.
  ASSERT_TRUE(report.contains("inpaint"));
  const auto& inpaint = report["inpaint"];
  EXPECT_TRUE(inpaint["voter"] == "egl" || inpaint["voter"] == "cpu") << inpaint["voter"];
  EXPECT_GT(inpaint["target_texels"].get<int>(), 0);
  EXPECT_GE(inpaint["iterations"].get<int>(), inpaint["scales"].get<int>());
  double phases = 0;
  for (const auto& [phase, ms] : inpaint["phases_ms"].items()) {
    EXPECT_GE(ms.get<double>(), 0.0) << phase;
    phases += ms.get<double>();
  }
  EXPECT_GT(phases, 0.0);
  EXPECT_LE(phases, report["timings_ms"]["inpaint"].get<double>() + 1.0);
  const std::vector<std::string> rules = {
      "root", "the parent's plane", "intersects parent", "biased (near twin)", "biased (far twin)",
      "central", "no crossing with parent"};
  for (const auto& part : report["parts"])
    EXPECT_NE(std::find(rules.begin(), rules.end(), part["placement"]["rule"].get<std::string>()),
              rules.end());
  for (const auto& entry : fs::directory_iterator(dir / "out"))  // no temporary files left behind
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
}

TEST_F(BuildCli, OnePartIsACompleteCreature) {
  const CliRun r = run("--image " + image() + " --annotations " +
                       write("a.json", kOnePart).string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_EQ(report["mesh"]["components"], 1);
  EXPECT_EQ(report["mesh"]["self_intersections"], 0);
  EXPECT_TRUE(report["mesh"]["closed"].get<bool>());
  const auto& n = report["parts"][0]["plane"]["normal"];
  EXPECT_NEAR(n[2].get<double>(), std::cos(35 * M_PI / 180), 1e-9);
}

// Contract cli.md: a shape never fails a build. A tail attached by name whose outline does not
// reach the body, and a frontal (90 degree) head with a midline: exit 0, one clean solid, and
// report.json says which repair fired, in which stage, and that an annotation gave way.
TEST_F(BuildCli, AShapeThatDoesNotBuildAsDrawnIsRepairedAndTheReportSaysHow) {
  const fs::path file = write("repair.json", R"({"format": "creatureshop.annotations", "version": 1,
    "image": {"width": 564, "height": 352},
    "parts": [{"name": "body", "outline": [[100, 120], [330, 110], [350, 240], [120, 250]]},
              {"name": "head", "outline": [[300, 60], [420, 60], [430, 170], [310, 180]],
               "symmetry": {"direction": [1, 0], "angle_deg": 90},
               "midline": [[362, 60], [366, 120], [370, 175]]},
              {"name": "tail", "attach_to": "body",
               "outline": [[380, 230], [470, 220], [480, 250], [385, 262]]}]})");
  const CliRun r = run("--image " + image() + " --annotations " + file.string() + " --out " +
                       (dir / "out").string() + " --no-inpaint");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(read(dir / "out" / "report.json"));
  EXPECT_EQ(report["mesh"]["components"], 1);
  EXPECT_EQ(report["mesh"]["self_intersections"], 0);
  EXPECT_TRUE(report["mesh"]["closed"].get<bool>());
  std::vector<std::string> warnings;
  for (const auto& w : report["warnings"]) warnings.push_back(w.get<std::string>());
  for (const auto& part : report["parts"]) {
    ASSERT_TRUE(part["fallbacks"].is_array()) << part["name"];
    bool weakened = false;
    for (const auto& f : part["fallbacks"]) {
      const std::string step = f["step"].get<std::string>();
      EXPECT_TRUE(f["stage"] == "model" || f["stage"] == "position" || f["stage"] == "union");
      weakened = weakened || f["weakens_annotation"].get<bool>();
      // Every repair is also a warning naming the part.
      const std::string name = part["name"].get<std::string>();
      EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) {
        return w.find("\"" + name + "\"") != std::string::npos &&
               w.find(step.substr(0, 20)) != std::string::npos;
      })) << step;
    }
    EXPECT_EQ(part["annotations_weakened"].get<bool>(), weakened) << part["name"];
    EXPECT_EQ(part["mesh"]["self_intersections"], 0) << part["name"];
  }
  EXPECT_TRUE(report["parts"][0]["fallbacks"].empty());  // the body builds as drawn
  ASSERT_EQ(report["parts"][2]["fallbacks"].size(), 1u);
  EXPECT_EQ(report["parts"][2]["fallbacks"][0]["stage"], "position");
  EXPECT_TRUE(report["parts"][2]["annotations_weakened"].get<bool>());
}

TEST_F(BuildCli, ADepthOffsetBeyondTheImageIsRejected) {
  const fs::path file = write("deep.json", R"({"format": "creatureshop.annotations", "version": 1,
    "image": {"width": 564, "height": 352},
    "parts": [{"name": "body", "outline": [[100, 100], [400, 90], [450, 250], [120, 260]],
               "depth_offset": 565}]})");
  const CliRun r = run("--image " + image() + " --annotations " + file.string() + " --out " +
                       (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("parts[0].depth_offset: must be -564 to 564, not 565"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(BuildCli, MalformedAnnotationsAreRejectedWithExitTwoAndNothingWritten) {
  const fs::path bad = write("bad.json", R"({"format": "creatureshop.annotations", "version": 1,
    "image": {"width": 564, "height": 352},
    "parts": [{"name": "body", "outline": [[0, 0], [100, 100], [100, 0], [0, 100]], "thickness": 50}]})");
  const CliRun r = run("--image " + image() + " --annotations " + bad.string() + " --out " +
                       (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bad.string() + ": parts[0].outline: polygon intersects itself"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(bad.string() + ": parts[0].thickness"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(BuildCli, ImageSizeMismatchAndBrokenInputsExitTwo) {
  std::string mismatched = kOnePart;
  mismatched.replace(mismatched.find("564"), 3, "600");
  CliRun r = run("--image " + image() + " --annotations " + write("m.json", mismatched).string() +
                 " --out " + (dir / "o1").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("image.width"), std::string::npos) << r.err;

  const fs::path not_image = write("drawing.png", "this is not a picture");
  r = run("--image " + not_image.string() + " --annotations " + write("a.json", kOnePart).string() +
          " --out " + (dir / "o2").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(not_image.string() + ": not a PNG or JPEG image"), std::string::npos)
      << r.err;

  r = run("--image " + image() + " --annotations " + write("e.json", "{").string() + " --out " +
          (dir / "o3").string());
  EXPECT_EQ(r.status, 2);
  r = run("--image " + image() + " --annotations " + (dir / "missing.json").string() + " --out " +
          (dir / "o4").string());
  EXPECT_EQ(r.status, 2);
  r = run("--image " + image());
  EXPECT_EQ(r.status, 2);
  r = run("--image " + image() + " --annotations " + write("a.json", kOnePart).string() +
          " --out " + (dir / "o5").string() + " --texture-size banana");
  EXPECT_EQ(r.status, 2);
  for (const char* out : {"o1", "o2", "o3", "o4", "o5"}) EXPECT_FALSE(fs::exists(dir / out)) << out;
}

}  // namespace
