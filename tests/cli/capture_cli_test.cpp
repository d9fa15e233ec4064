// `creatureshop capture` and `creatureshop suggest` as shared/contracts/cli.md specifies: exit
// status, the child-facing first line of stderr, and no output file unless it was written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pipeline/capture/capture.h"
#include "pipeline/io/annotations.h"
#include "tests/pipeline/capture/synthetic_photo.h"

namespace cs::capture {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string first_line;  // of stderr
  std::string err;
};

class CaptureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cs_capture_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string(CS_BINARY_DIR) + "/bin/creatureshop " + args + " 2> " +
                            err.string() + " > /dev/null";
    const int raw = std::system(cmd.c_str());
    CliRun r;
    EXPECT_TRUE(WIFEXITED(raw)) << "ended by a signal: " << cmd;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    r.err = ss.str();
    r.first_line = r.err.substr(0, r.err.find('\n'));
    fs::remove(err);
    return r;
  }

  fs::path write_photo(const std::string& name, const cv::Mat& img) {
    const fs::path p = dir_ / name;
    EXPECT_TRUE(cv::imwrite(p.string(), img));
    return p;
  }

  int files_in_dir() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      (void)e;
      ++n;
    }
    return n;
  }

  fs::path dir_;
};

TEST_F(CaptureCli, WritesTheRectifiedDrawing) {
  const auto d = testing::make_test_drawing(PaperSize::kA4, true);
  testing::PhotoSpec spec;
  spec.rotation_deg = 15;
  const fs::path photo = write_photo("photo.jpg", testing::make_photo(d.sheet, spec).photo);
  const fs::path out = dir_ / "drawing.png";
  const CliRun r = run("capture --photo " + photo.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const cv::Mat drawing = cv::imread(out.string());
  EXPECT_EQ(drawing.size(), cv::Size(1754, 1240));
  EXPECT_EQ(files_in_dir(), 2);  // photo and drawing: no temporary left

  // And its suggestions pass the annotation loader.
  const fs::path ann = dir_ / "annotations.json";
  const CliRun s = run("suggest --image " + out.string() + " --out " + ann.string());
  EXPECT_EQ(s.status, 0) << s.err;
  cs::AnnotationLoadOptions opt;
  opt.drawing_size = Eigen::Vector2i(1754, 1240);
  const auto loaded = cs::load_annotations(ann, opt);
  EXPECT_TRUE(loaded.ok());
  ASSERT_TRUE(loaded.annotations.has_value());
  EXPECT_EQ(loaded.annotations->parts.size(), 1u);
  EXPECT_EQ(loaded.annotations->parts[0].landmarks.size(), 1u);
  EXPECT_EQ(loaded.annotations->parts[0].symmetry.kind, cs::SymmetryAnnotation::Kind::kAuto);
}

TEST_F(CaptureCli, RefusedPhotosSayWhyAndWriteNothing) {
  const fs::path out = dir_ / "drawing.png";
  struct Case {
    std::string name;
    cv::Mat photo;
    Refusal refusal;
  };
  const auto blank = testing::make_test_drawing(PaperSize::kA4, true, false);
  const auto full = testing::make_test_drawing(PaperSize::kA4, true);
  testing::PhotoSpec cut;
  cut.offset = cv::Point2d(420, 0);
  testing::PhotoSpec dark;
  dark.exposure = 0.012;
  testing::PhotoSpec blurred;
  blurred.blur_sigma = 5;
  const Case cases[] = {
      {"blank.png", testing::make_photo(blank.sheet, {}).photo, Refusal::kBlank},
      {"table.png", testing::make_background({1600, 1200}, 5), Refusal::kNoSheet},
      {"cut.png", testing::make_photo(full.sheet, cut).photo, Refusal::kSheetCutOff},
      {"dark.png", testing::make_photo(full.sheet, dark).photo, Refusal::kTooDark},
      {"blurred.png", testing::make_photo(full.sheet, blurred).photo, Refusal::kTooBlurred},
  };
  for (const auto& c : cases) {
    const fs::path photo = write_photo(c.name, c.photo);
    const CliRun r = run("capture --photo " + photo.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
    EXPECT_EQ(r.first_line, std::string(refusal_message(c.refusal))) << c.name;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

TEST_F(CaptureCli, BrokenFilesAreRefusedNotCrashed) {
  const fs::path out = dir_ / "drawing.png";
  std::ofstream(dir_ / "empty.png").close();
  std::ofstream(dir_ / "garbage.png") << "this is not an image";
  {
    // A valid PNG signature and header claiming 100000 x 100000 pixels, then nothing.
    const unsigned char huge[] = {0x89, 'P',  'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0,    0, 0,
                                  13,   'I',  'H', 'D', 'R',  0,    1,    0x86, 0xA0, 0, 1,
                                  0x86, 0xA0, 8,   2,   0,    0,    0,    0,    0,    0, 0};
    std::ofstream(dir_ / "huge.png", std::ios::binary)
        .write(reinterpret_cast<const char*>(huge), sizeof huge);
  }
  for (const char* name : {"empty.png", "garbage.png", "huge.png", "missing.png"}) {
    const CliRun r = run("capture --photo " + (dir_ / name).string() + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_EQ(r.first_line, std::string(refusal_message(Refusal::kUnreadable))) << name;
    EXPECT_FALSE(fs::exists(out));
    const CliRun s =
        run("suggest --image " + (dir_ / name).string() + " --out " + (dir_ / "a.json").string());
    EXPECT_EQ(s.status, 2) << name << ": " << s.err;
    EXPECT_FALSE(fs::exists(dir_ / "a.json"));
  }
  EXPECT_EQ(run("capture --photo").status, 2);
  EXPECT_EQ(run("capture --out " + out.string()).status, 2);
  EXPECT_EQ(run("suggest --bogus").status, 2);
}

TEST_F(CaptureCli, SuggestRefusesABlankDrawing) {
  const auto blank = testing::make_test_drawing(PaperSize::kA4, true, false);
  const fs::path img = write_photo("blank.png", blank.sheet);
  const CliRun r = run("suggest --image " + img.string() + " --out " + (dir_ / "a.json").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.first_line, std::string(refusal_message(Refusal::kBlank)));
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));
}

TEST_F(CaptureCli, UnwritableOutputIsAnInternalFailure) {
  const auto d = testing::make_test_drawing(PaperSize::kA4, true);
  const fs::path photo = write_photo("photo.png", testing::make_photo(d.sheet, {}).photo);
  const CliRun r = run("capture --photo " + photo.string() + " --out " +
                       (dir_ / "no" / "such" / "dir.png").string());
  EXPECT_EQ(r.status, 1) << r.err;
}

}  // namespace
}  // namespace cs::capture
