#include "pipeline/export/preview_image.h"
#include "render/gles_mesh_renderer.h"
#include "tests/render/test_meshes.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace cs {
namespace {

namespace fs = std::filesystem;
using render::testing::drawing_like_texture;
using render::testing::read_textured_obj;
using render::testing::two_sphere_creature;

MeshRenderer& egl_renderer() {
  static std::unique_ptr<MeshRenderer> instance = [] {
    render::register_mesh_renderers();
    PipelineExpected<std::unique_ptr<MeshRenderer>> created = create_mesh_renderer("egl");
    if (!created) ADD_FAILURE() << created.error().message;
    return created ? std::move(*created) : nullptr;
  }();
  if (!instance) throw std::runtime_error("no renderer");
  return *instance;
}

fs::path output_dir() {
  const fs::path dir = fs::path(CS_BINARY_DIR) / "test_output" / "preview";
  fs::create_directories(dir);
  return dir;
}

// Pixels of `image` inside `area` that differ from `colour` by more than `tolerance`.
int differing(const cv::Mat& image, cv::Rect area, const cv::Scalar& colour, int tolerance) {
  cv::Mat d;
  cv::absdiff(image(area), colour, d);
  cv::Mat mx;
  cv::cvtColor(d, mx, cv::COLOR_BGR2GRAY);  // rough; exact per-channel check below
  int n = 0;
  for (int r = 0; r < d.rows; ++r) {
    for (int c = 0; c < d.cols; ++c) {
      const cv::Vec3b v = d.at<cv::Vec3b>(r, c);
      n += std::max({v[0], v[1], v[2]}) > tolerance;
    }
  }
  return n;
}

TEST(PreviewImage, LaysOutLabelledViewsOfTheCreature) {
  const cv::Size drawing(400, 300);
  const TexturedMesh creature = two_sphere_creature(drawing, drawing_like_texture(drawing));
  const PreviewOptions options;  // 3 views of 512 px
  PipelineExpected<cv::Mat> preview = compose_preview(egl_renderer(), creature, options);
  ASSERT_TRUE(preview.has_value()) << preview.error().message;
  {
    const auto w = write_preview_png(output_dir() / "two_spheres.png", *preview);
    ASSERT_TRUE(w) << w.error().message;
  }
  const cv::Mat& image = *preview;
  const int panel = 512, gutter = 16, band = 512 / 12;
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.size(), cv::Size(3 * panel + 4 * gutter, panel + band + 2 * gutter));
  const cv::Scalar bg = options.background;
  EXPECT_EQ(image.at<cv::Vec3b>(0, 0), cv::Vec3b(246, 244, 242));
  EXPECT_EQ(differing(image, cv::Rect(0, 0, image.cols, gutter), bg, 0), 0);  // top margin

  std::vector<cv::Mat> panels;
  for (int i = 0; i < 3; ++i) {
    const cv::Rect area(gutter + i * (panel + gutter), gutter, panel, panel);
    panels.push_back(image(area).clone());
    // The creature fills a good part of each panel and is centred in it.
    cv::Mat diff;
    cv::absdiff(image(area), bg, diff);
    cv::Mat gray;
    cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
    cv::Mat shape = gray > 40;
    EXPECT_GT(cv::countNonZero(shape), panel * panel / 6) << "panel " << i;
    const cv::Moments m = cv::moments(shape, true);
    EXPECT_NEAR(m.m10 / m.m00, panel / 2.0, panel * 0.12) << "panel " << i;
    EXPECT_NEAR(m.m01 / m.m00, panel / 2.0, panel * 0.12) << "panel " << i;
    // A label under each panel: dark text pixels in the band, not on the panel edges.
    const cv::Rect label(area.x, area.y + panel, panel, band);
    EXPECT_GT(differing(image, label, bg, 80), 50) << "panel " << i;
    EXPECT_EQ(differing(image, cv::Rect(label.x, label.y, 40, band), bg, 0), 0);
    // The contact shadow: just below the creature, darker than the paper, not black.
    cv::Mat points;
    cv::findNonZero(shape, points);
    const cv::Rect box = cv::boundingRect(points);
    const int below = std::min(box.y + box.height + 2, panel - 1);
    const cv::Vec3b shadow = image(area).at<cv::Vec3b>(below, box.x + box.width / 2);
    EXPECT_LT(shadow[1], 240) << "panel " << i;
    EXPECT_GT(shadow[1], 150) << "panel " << i;
  }
  // The views differ from each other (novel views are not the drawing's).
  EXPECT_GT(cv::norm(panels[0], panels[1], cv::NORM_L1) / panels[0].total(), 10.0);
  EXPECT_GT(cv::norm(panels[0], panels[2], cv::NORM_L1) / panels[0].total(), 10.0);
  EXPECT_GT(cv::norm(panels[1], panels[2], cv::NORM_L1) / panels[1].total(), 10.0);
}

TEST(PreviewImage, SpotTheCowFromTheSharedTestData) {
  std::string error;
  const fs::path spot = "/work/shared/testdata/spot";
  if (!fs::exists(spot / "spot.obj")) GTEST_SKIP() << "no shared test data here";
  // Spot is about 1 unit across around the origin, facing -Z: scale to drawing pixels and turn
  // it to face the viewer as a drawn creature does.
  TexturedMesh cow = read_textured_obj((spot / "spot.obj").string(),
                                       (spot / "spot_texture.png").string(), 300.0, error);
  ASSERT_TRUE(error.empty()) << error;
  cow.mesh.V.col(0) *= -1;
  cow.mesh.V.col(2) *= -1;
  PipelineExpected<cv::Mat> preview = compose_preview(egl_renderer(), cow);
  ASSERT_TRUE(preview.has_value()) << preview.error().message;
  {
    const auto w = write_preview_png(output_dir() / "spot.png", *preview);
    ASSERT_TRUE(w) << w.error().message;
  }
  EXPECT_EQ(preview->cols, 3 * 512 + 4 * 16);
}

TEST(PreviewImage, WritesAtomicallyAndReadsBackTheSame) {
  cv::Mat image(40, 60, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::circle(image, {30, 20}, 10, cv::Scalar(255, 0, 0), cv::FILLED);
  const fs::path file = output_dir() / "roundtrip.png";
  fs::remove(file);
  {
    const auto w = write_preview_png(file, image);
    ASSERT_TRUE(w) << w.error().message;
  }
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(write_preview_png(output_dir() / "no_such_dir" / "x.png", image));
  EXPECT_FALSE(fs::exists(output_dir() / "no_such_dir" / "x.png"));
  EXPECT_FALSE(write_preview_png(file, cv::Mat()));
}

// A renderer that fails (a backend losing its device, or a broken one).
class FailingRenderer final : public MeshRenderer {
 public:
  explicit FailingRenderer(bool short_answer) : short_answer_(short_answer) {}
  std::string_view backend() const override { return "failing"; }
  std::vector<PipelineExpected<MeshRender>> render(const TexturedMesh&,
                                                   const std::vector<MeshCamera>& cameras,
                                                   const MeshRenderOptions&) override {
    if (short_answer_) return {};
    return std::vector<PipelineExpected<MeshRender>>(
        cameras.size(), pipeline_error(PipelineErrc::kRender, "device lost"));
  }

 private:
  bool short_answer_;
};

TEST(PreviewImage, FailuresComeBackAsMessages) {
  const cv::Size drawing(100, 80);
  const TexturedMesh creature = two_sphere_creature(drawing, drawing_like_texture(drawing));
  FailingRenderer failing(false), silent(true);
  PipelineExpected<cv::Mat> a = compose_preview(failing, creature);
  ASSERT_FALSE(a.has_value());
  EXPECT_EQ(a.error().code, PipelineErrc::kRender);
  EXPECT_NE(a.error().message.find("device lost"), std::string::npos) << a.error().message;
  EXPECT_NE(a.error().message.find("As drawn"), std::string::npos) << a.error().message;
  PipelineExpected<cv::Mat> b = compose_preview(silent, creature);
  ASSERT_FALSE(b.has_value());
  EXPECT_NE(b.error().message.find("returned 0 images"), std::string::npos) << b.error().message;

  PreviewOptions none;
  none.views.clear();
  EXPECT_FALSE(compose_preview(egl_renderer(), creature, none).has_value());
  PreviewOptions tiny;
  tiny.panel_size = 4;
  EXPECT_FALSE(compose_preview(egl_renderer(), creature, tiny).has_value());
  EXPECT_FALSE(compose_preview(egl_renderer(), TexturedMesh{}).has_value());
  // A missing font falls back to OpenCV's own.
  PreviewOptions no_font;
  no_font.font_file = "/nonexistent/font.ttf";
  no_font.panel_size = 128;
  PipelineExpected<cv::Mat> fallback = compose_preview(egl_renderer(), creature, no_font);
  ASSERT_TRUE(fallback.has_value()) << fallback.error().message;
  EXPECT_EQ(fallback->rows, 128 + 24 + 32);
}

}  // namespace
}  // namespace cs
