#include "pipeline/export/mesh_renderer.h"
#include "render/egl_context.h"
#include "render/gl_resources.h"
#include "render/gles_mesh_renderer.h"
#include "tests/render/test_meshes.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

namespace cs::render {
namespace {

using namespace cs::render::testing;

// One renderer for the whole binary (context creation costs ~0.3 s on llvmpipe).
MeshRenderer& renderer() {
  static std::unique_ptr<MeshRenderer> instance = [] {
    auto r = make_gles_mesh_renderer();
    if (!r) {
      ADD_FAILURE() << "no renderer: " << r.error().message;
      return std::unique_ptr<MeshRenderer>();
    }
    return std::move(*r);
  }();
  if (!instance) throw std::runtime_error("no renderer");
  return *instance;
}

// Saves renders for a look (build/test_output/render/NAME.png).
void save(const std::string& name, const cv::Mat& image) {
  const std::filesystem::path dir = std::filesystem::path(CS_BINARY_DIR) / "test_output" / "render";
  std::filesystem::create_directories(dir);
  cv::imwrite((dir / (name + ".png")).string(), image);
}

cv::Mat bgr(const cv::Mat& bgra) {
  cv::Mat out;
  cv::cvtColor(bgra, out, cv::COLOR_BGRA2BGR);
  return out;
}

// Pixels fully covered in the GL render: alpha 255.
cv::Mat fully_covered(const cv::Mat& bgra) {
  cv::Mat alpha;
  cv::extractChannel(bgra, alpha, 3);
  return alpha == 255;
}

struct Diff {
  double mean = 0;    // mean abs difference per channel over the region
  double within = 0;  // fraction of pixels whose max channel difference <= tolerance
  int pixels = 0;
};

Diff compare(const cv::Mat& a, const cv::Mat& b, const cv::Mat& region, int tolerance) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  Diff out;
  long long sum = 0, ok = 0;
  for (int r = 0; r < d.rows; ++r) {
    for (int c = 0; c < d.cols; ++c) {
      if (!region.at<uchar>(r, c)) continue;
      const cv::Vec3b v = d.at<cv::Vec3b>(r, c);
      sum += v[0] + v[1] + v[2];
      ok += std::max({v[0], v[1], v[2]}) <= tolerance;
      ++out.pixels;
    }
  }
  if (out.pixels > 0) {
    out.mean = static_cast<double>(sum) / (3.0 * out.pixels);
    out.within = static_cast<double>(ok) / out.pixels;
  }
  return out;
}

TEST(GlesMeshRenderer, DrawingViewOfAProjectedQuadIsTheTextureExactly) {
  const cv::Size drawing(160, 120);
  const cv::Mat texture = drawing_like_texture(drawing);
  const TexturedMesh quad = projected_rectangle(0, 0, 160, 120, 0, drawing, texture);
  PipelineExpected<MeshRender> out = renderer().render(quad, drawing_view_camera(drawing), {});
  ASSERT_TRUE(out.has_value()) << out.error().message;
  save("quad_drawing_view", out->image);
  ASSERT_EQ(out->image.size(), drawing);
  EXPECT_EQ(cv::countNonZero(out->mask), drawing.area());
  const Diff d = compare(bgr(out->image), texture, out->mask, 0);
  EXPECT_EQ(d.within, 1.0) << "mean " << d.mean;  // texel centres sampled exactly
}

TEST(GlesMeshRenderer, DrawingViewScaledMatchesOpenCvResampling) {
  const cv::Size drawing(96, 64);
  const cv::Mat texture = smooth_texture(drawing);
  const TexturedMesh quad = projected_rectangle(0, 0, 96, 64, 0, drawing, texture);
  // Magnified: GL bilinear = cv::resize INTER_LINEAR (same half-pixel centres, clamped edges).
  {
    PipelineExpected<MeshRender> out =
        renderer().render(quad, drawing_view_camera(drawing, 2.5), {});
    ASSERT_TRUE(out.has_value()) << out.error().message;
    ASSERT_EQ(out->image.size(), cv::Size(240, 160));
    cv::Mat expected;
    cv::resize(texture, expected, out->image.size(), 0, 0, cv::INTER_LINEAR);
    const Diff d = compare(bgr(out->image), expected, out->mask, 2);
    EXPECT_LT(d.mean, 0.6);
    EXPECT_GT(d.within, 0.999);
  }
  // Halved: mip level 1 (2 x 2 box) = INTER_AREA.
  {
    PipelineExpected<MeshRender> out =
        renderer().render(quad, drawing_view_camera(drawing, 0.5), {});
    ASSERT_TRUE(out.has_value()) << out.error().message;
    ASSERT_EQ(out->image.size(), cv::Size(48, 32));
    cv::Mat expected;
    cv::resize(texture, expected, out->image.size(), 0, 0, cv::INTER_AREA);
    const Diff d = compare(bgr(out->image), expected, out->mask, 2);
    EXPECT_LT(d.mean, 0.6);
    EXPECT_GT(d.within, 0.99);
  }
}

TEST(GlesMeshRenderer, DrawingViewOfAProjectedSphereMatchesTheDrawingInsideTheMask) {
  const cv::Size drawing(240, 200);
  const cv::Mat texture = drawing_like_texture(drawing);
  const Eigen::Vector3d centre(120, 100, 0);
  const double radius = 80;
  const TexturedMesh sphere = projected_sphere(centre, radius, 48, 96, drawing, texture);
  PipelineExpected<MeshRender> out = renderer().render(sphere, drawing_view_camera(drawing), {});
  ASSERT_TRUE(out.has_value()) << out.error().message;
  save("sphere_drawing_view", out->image);
  const cv::Mat inside = fully_covered(out->image);
  const Diff d = compare(bgr(out->image), texture, inside, 1);
  EXPECT_LT(d.mean, 0.1);
  EXPECT_GT(d.within, 0.999) << "mean " << d.mean;
  // The mask is the silhouette disc: area within 1% of pi r^2 (the polygon is a little smaller),
  // centred where the drawing puts it: u = X, v = H - Y, pixel index = position - 0.5.
  const double area = cv::countNonZero(out->mask);
  EXPECT_NEAR(area / (3.14159265 * radius * radius), 1.0, 0.01);
  const cv::Moments m = cv::moments(out->mask, true);
  EXPECT_NEAR(m.m10 / m.m00, 120.0 - 0.5, 0.05);
  EXPECT_NEAR(m.m01 / m.m00, 200.0 - 100.0 - 0.5, 0.05);
}

TEST(GlesMeshRenderer, DrawingViewOfARealDrawingOnACreatureShapeIsTheDrawing) {
  // The pig example (MIT, AnimatedDrawings) on a body-and-head shape, textured by projection.
  const cv::Mat drawing =
      cv::imread(std::string(CS_SOURCE_DIR) + "/examples/pig/drawing.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(drawing.empty());
  const TexturedMesh creature = two_sphere_creature(drawing.size(), drawing);
  for (double scale : {1.0, 0.5}) {
    PipelineExpected<MeshRender> out =
        renderer().render(creature, drawing_view_camera(drawing.size(), scale), {});
    ASSERT_TRUE(out.has_value()) << out.error().message;
    save(scale == 1.0 ? "pig_drawing_view" : "pig_drawing_view_half", out->image);
    cv::Mat expected = drawing;
    if (scale != 1.0) cv::resize(drawing, expected, out->image.size(), 0, 0, cv::INTER_AREA);
    const Diff d =
        compare(bgr(out->image), expected, fully_covered(out->image), scale == 1.0 ? 0 : 2);
    EXPECT_GT(d.pixels, scale * scale * 40000);
    // Scale 1: every fully covered pixel is exactly the drawing's. Half: within 2 levels of the
    // 2 x 2 box average (mip level 1) on 99 % of them.
    EXPECT_GT(d.within, scale == 1.0 ? 0.9999 : 0.99) << "mean " << d.mean;
    EXPECT_LT(d.mean, scale == 1.0 ? 0.01 : 0.6);
  }
}

TEST(GlesMeshRenderer, NovelViewsMatchACpuReference) {
  const cv::Mat texture = smooth_texture({128, 64});
  const TexturedMesh sphere = lat_long_sphere({0, 0, 0}, 1.0, 32, 64, texture);
  for (double distance : {0.0, 3.0}) {
    OrbitViewOptions view{.yaw_degrees = 35,
                          .pitch_degrees = 20,
                          .margin = 0.05,
                          .perspective_distance_radii = distance};
    const MeshCamera camera = orbit_camera(sphere.mesh, {256, 256}, view);
    PipelineExpected<MeshRender> out = renderer().render(sphere, camera, {});
    ASSERT_TRUE(out.has_value()) << out.error().message;
    save(distance > 0 ? "sphere_perspective" : "sphere_orthographic", out->image);
    cv::Mat covered;
    const cv::Mat expected = reference_render(sphere, camera, covered);
    save(distance > 0 ? "sphere_perspective_reference" : "sphere_orthographic_reference", expected);
    // Coverage: intersection over union of the masks.
    const double inter = cv::countNonZero(out->mask & covered);
    const double uni = cv::countNonZero(out->mask | covered);
    EXPECT_GT(inter / uni, 0.99);
    cv::Mat interior;
    cv::erode(covered, interior, cv::Mat());
    interior &= fully_covered(out->image);
    const Diff d = compare(bgr(out->image), expected, interior, 6);
    EXPECT_LT(d.mean, 1.5) << "distance " << distance;
    EXPECT_GT(d.within, 0.99) << "distance " << distance;
    EXPECT_GT(d.pixels, 30000);
  }
}

TEST(GlesMeshRenderer, OrbitViewsShowTheSidesTheyFace) {
  const TexturedMesh box = coloured_box({0, 0, 0}, {100, 60, 40});
  auto colour_count = [](const cv::Mat& image, const cv::Vec3b& colour) {
    int n = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const cv::Vec4b p = image.at<cv::Vec4b>(r, c);
        n += p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2];
      }
    }
    return n;
  };
  struct Case {
    double yaw, pitch;
    std::array<bool, 6> visible;  // +X, -X, +Y, -Y, +Z, -Z
  };
  const Case cases[] = {
      {30, 20, {true, false, true, false, true, false}},
      {-30, -20, {false, true, false, true, true, false}},
      {150, 20, {true, false, true, false, false, true}},
  };
  for (const Case& c : cases) {
    const MeshCamera camera = orbit_camera(box.mesh, {200, 200}, {c.yaw, c.pitch});
    PipelineExpected<MeshRender> out = renderer().render(box, camera, {});
    ASSERT_TRUE(out.has_value()) << out.error().message;
    save("box_yaw" + std::to_string(static_cast<int>(c.yaw)), out->image);
    for (int f = 0; f < 6; ++f) {
      const int n = colour_count(out->image, kBoxFaceColours[f]);
      if (c.visible[f]) {
        EXPECT_GT(n, 500) << "face " << f << " at yaw " << c.yaw;
      } else {
        EXPECT_EQ(n, 0) << "face " << f << " at yaw " << c.yaw;
      }
    }
    // Framing: the mask's bounding box touches the margin on its limiting axis and stays inside.
    cv::Mat points;
    cv::findNonZero(out->mask, points);
    const cv::Rect bounds = cv::boundingRect(points);
    const int margin = static_cast<int>(0.06 * 200);
    EXPECT_GE(bounds.x, margin - 1);
    EXPECT_GE(bounds.y, margin - 1);
    EXPECT_LE(bounds.x + bounds.width, 200 - margin + 1);
    EXPECT_LE(bounds.y + bounds.height, 200 - margin + 1);
    EXPECT_TRUE(std::abs(bounds.width - (200 - 2 * margin)) <= 2 ||
                std::abs(bounds.height - (200 - 2 * margin)) <= 2);
  }
}

TEST(GlesMeshRenderer, DepthTestKeepsTheNearerQuadFromEitherSide) {
  const cv::Size drawing(64, 64);
  cv::Mat red(drawing, CV_8UC3, cv::Scalar(0, 0, 255)),
      blue(drawing, CV_8UC3, cv::Scalar(255, 0, 0));
  // Near red quad first in the face list, far blue quad last and bigger; one texture atlas:
  // left half red, right half blue.
  cv::Mat atlas;
  cv::hconcat(red, blue, atlas);
  TexturedMesh near_quad = projected_rectangle(16, 16, 48, 48, 10, {128, 64}, atlas);
  TexturedMesh far_quad = projected_rectangle(8, 8, 56, 56, -10, {128, 64}, atlas);
  far_quad.uv.col(0).array() += 0.5;  // the blue half
  TexturedMesh both = near_quad;
  both.mesh.V.conservativeResize(8, 3);
  both.mesh.V.bottomRows(4) = far_quad.mesh.V;
  both.mesh.F.conservativeResize(4, 3);
  both.mesh.F.bottomRows(2) = far_quad.mesh.F.array() + 4;
  both.uv.conservativeResize(8, 2);
  both.uv.bottomRows(4) = far_quad.uv;
  both.face_uv = both.mesh.F;

  MeshCamera front = drawing_view_camera(drawing);
  PipelineExpected<MeshRender> out = renderer().render(both, front, {});
  ASSERT_TRUE(out.has_value()) << out.error().message;
  EXPECT_EQ(out->image.at<cv::Vec4b>(32, 32), cv::Vec4b(0, 0, 255, 255));  // red in front
  EXPECT_EQ(out->image.at<cv::Vec4b>(10, 10), cv::Vec4b(255, 0, 0, 255));  // blue around it
  EXPECT_EQ(out->image.at<cv::Vec4b>(2, 2)[3], 0);                         // nothing there
  // From behind (yaw 180) the blue quad is the nearer one and hides the red.
  const MeshCamera back = orbit_camera(both.mesh, drawing, {.yaw_degrees = 180});
  out = renderer().render(both, back, {});
  ASSERT_TRUE(out.has_value()) << out.error().message;
  save("depth_back", out->image);
  int red_pixels = 0;
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c)
      red_pixels += out->image.at<cv::Vec4b>(r, c) == cv::Vec4b(0, 0, 255, 255);
  }
  EXPECT_EQ(red_pixels, 0);
  EXPECT_EQ(out->image.at<cv::Vec4b>(32, 32), cv::Vec4b(255, 0, 0, 255));
}

TEST(GlesMeshRenderer, HeadlightShadesAndNovelViewsDiffer) {
  const TexturedMesh sphere = lat_long_sphere({0, 0, 0}, 1.0, 32, 64, smooth_texture({128, 64}));
  const MeshCamera camera = orbit_camera(sphere.mesh, {128, 128}, {});
  TexturedMesh plain = sphere;
  plain.texture = cv::Mat();
  MeshRenderOptions lit;
  lit.shading = MeshShading::kHeadlight;
  lit.ambient = 0.4;
  PipelineExpected<MeshRender> unlit_out = renderer().render(plain, camera, {});
  PipelineExpected<MeshRender> lit_out = renderer().render(plain, camera, lit);
  ASSERT_TRUE(unlit_out.has_value()) << unlit_out.error().message;
  ASSERT_TRUE(lit_out.has_value()) << lit_out.error().message;
  save("sphere_headlight", lit_out->image);
  // Unlit: the flat colour everywhere inside. Lit: bright where the normal meets the light
  // (up-left of centre), down to ~ambient at the far silhouette.
  const cv::Mat inside = fully_covered(unlit_out->image);
  double lo = 255, hi = 0;
  for (int r = 0; r < 128; ++r) {
    for (int c = 0; c < 128; ++c) {
      if (!inside.at<uchar>(r, c)) continue;
      EXPECT_EQ(unlit_out->image.at<cv::Vec4b>(r, c)[1], 200);
      const double g = lit_out->image.at<cv::Vec4b>(r, c)[1];
      lo = std::min(lo, g);
      hi = std::max(hi, g);
    }
  }
  EXPECT_GT(hi, 195);
  EXPECT_LT(lo, 200 * 0.4 + 25);
  // Up-left brighter than down-right.
  EXPECT_GT(lit_out->image.at<cv::Vec4b>(45, 50)[1], lit_out->image.at<cv::Vec4b>(83, 78)[1] + 40);

  PipelineExpected<MeshRender> a = renderer().render(sphere, camera, {});
  PipelineExpected<MeshRender> b =
      renderer().render(sphere, orbit_camera(sphere.mesh, {128, 128}, {60, 0}), {});
  ASSERT_TRUE(a.has_value() && b.has_value());
  cv::Mat d;
  cv::absdiff(bgr(a->image), bgr(b->image), d);
  EXPECT_GT(cv::mean(d, a->mask)[0] + cv::mean(d, a->mask)[1], 20.0);
}

TEST(GlesMeshRenderer, BatchedViewsEqualSingleRenders) {
  const TexturedMesh box = coloured_box({0, 0, 0}, {10, 20, 30});
  std::vector<MeshCamera> cameras = {orbit_camera(box.mesh, {100, 80}, {20, 10}),
                                     orbit_camera(box.mesh, {64, 64}, {-70, 30})};
  auto batch = renderer().render(box, cameras, {});
  ASSERT_EQ(batch.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(batch[i].has_value()) << batch[i].error().message;
    PipelineExpected<MeshRender> single = renderer().render(box, cameras[i], {});
    ASSERT_TRUE(single.has_value());
    EXPECT_EQ(cv::norm(batch[i]->image, single->image, cv::NORM_INF), 0.0);
  }
}

TEST(GlesMeshRenderer, BadInputGivesErrorsNotCrashes) {
  const TexturedMesh good = coloured_box({0, 0, 0}, {1, 1, 1});
  const MeshCamera camera = orbit_camera(good.mesh, {32, 32}, {});
  auto expect_error = [&](const TexturedMesh& mesh, const MeshCamera& cam, const char* what) {
    PipelineExpected<MeshRender> out = renderer().render(mesh, cam, {});
    ASSERT_FALSE(out.has_value()) << what;
    EXPECT_EQ(out.error().code, PipelineErrc::kInvalidInput) << what;
  };
  TexturedMesh bad = good;
  bad.mesh.F(3, 1) = 99;
  expect_error(bad, camera, "vertex index");
  bad = good;
  bad.face_uv(0, 0) = -1;
  expect_error(bad, camera, "uv index");
  bad = good;
  bad.mesh.V(0, 0) = std::nan("");
  expect_error(bad, camera, "nan");
  bad = good;
  bad.texture = cv::Mat(4, 4, CV_8UC1, cv::Scalar(1));
  expect_error(bad, camera, "texture type");
  bad = good;
  bad.face_uv.resize(1, 3);
  expect_error(bad, camera, "face_uv rows");
  expect_error(TexturedMesh{}, camera, "empty mesh");
  MeshCamera cam = camera;
  cam.image_size = {0, 10};
  expect_error(good, cam, "empty size");
  cam = camera;
  cam.image_size = {100000, 10};
  expect_error(good, cam, "huge size");
  cam = camera;
  cam.perspective_distance = 0.1;  // inside the box
  expect_error(good, cam, "camera inside");
  cam = camera;
  cam.scale = -1;
  expect_error(good, cam, "negative scale");
  // And the renderer still works afterwards.
  EXPECT_TRUE(renderer().render(good, camera, {}).has_value());
}

TEST(GlesMeshRenderer, CoexistsWithAnotherContextInTheProcess) {
  const TexturedMesh box = coloured_box({0, 0, 0}, {10, 10, 10});
  const MeshCamera camera = orbit_camera(box.mesh, {48, 48}, {20, 20});
  PipelineExpected<MeshRender> before = renderer().render(box, camera, {});
  ASSERT_TRUE(before.has_value()) << before.error().message;
  // Another component (inpainting) makes its own context current and draws in it.
  auto other = EglContext::create();
  ASSERT_TRUE(other) << other.error().message;
  ASSERT_TRUE((*other)->is_current());
  auto fb = Framebuffer::create((*other)->capabilities(), {8, 8});
  ASSERT_TRUE(fb) << fb.error().message;
  fb->bind();
  glClearColor(1, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  PipelineExpected<MeshRender> after = renderer().render(box, camera, {});
  ASSERT_TRUE(after.has_value()) << after.error().message;
  EXPECT_EQ(cv::norm(before->image, after->image, cv::NORM_INF), 0.0);
  // The other context's framebuffer is untouched.
  ASSERT_TRUE((*other)->make_current());
  auto red = fb->read_color();
  ASSERT_TRUE(red) << red.error().message;
  EXPECT_EQ(red->at<cv::Vec4b>(4, 4), cv::Vec4b(0, 0, 255, 255));
}

TEST(MeshRendererRegistry, UnknownAndRegisteredBackends) {
  auto unknown = create_mesh_renderer("no-such-backend");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().code, PipelineErrc::kUnavailable);
  EXPECT_NE(unknown.error().message.find("no-such-backend"), std::string::npos);
  register_mesh_renderers();
  auto egl = create_mesh_renderer("egl");
  ASSERT_TRUE(egl.has_value()) << egl.error().message;
  EXPECT_EQ((*egl)->backend(), "egl");
  const auto names = mesh_renderers();
  EXPECT_NE(std::find(names.begin(), names.end(), "egl"), names.end());
}

}  // namespace
}  // namespace cs::render
