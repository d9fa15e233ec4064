#include "render/egl_context.h"
#include "render/gl_resources.h"
#include "tests/render/render_test_util.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace cs::render {
namespace {

using testing::shared_context;

// Solid-colour triangles at a given depth, positions in clip space.
constexpr const char* kSolidVertex = R"(#version 300 es
layout(location = 0) in vec3 position;
void main() { gl_Position = vec4(position, 1.0); }
)";
constexpr const char* kSolidFragment = R"(#version 300 es
precision highp float;
uniform vec4 colour;
out vec4 fragment;
void main() { fragment = colour; }
)";

// Draws the triangles (xyz per vertex, clip space) in one colour with the current state.
void draw_triangles(GLuint program, const std::vector<float>& xyz, const cv::Vec4f& colour) {
  GlVertexArray vao = make_vertex_array();
  GlBuffer vbo = make_buffer();
  glBindVertexArray(vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(xyz.size() * sizeof(float)), xyz.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glUseProgram(program);
  glUniform4f(glGetUniformLocation(program, "colour"), colour[0], colour[1], colour[2], colour[3]);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(xyz.size() / 3));
  glBindVertexArray(0);
}

// Two triangles covering [x0,x1] x [y0,y1] in clip space at depth z.
std::vector<float> rect(float x0, float y0, float x1, float y1, float z) {
  return {x0, y0, z, x1, y0, z, x1, y1, z, x0, y0, z, x1, y1, z, x0, y1, z};
}

TEST(EglContext, CreatesAGles3ContextHeadless) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  EXPECT_GE(context->gles_major_version(), 3);
  EXPECT_FALSE(context->gl_renderer().empty());
  EXPECT_NE(context->gl_version().find("OpenGL ES"), std::string::npos) << context->gl_version();
  EXPECT_TRUE(context->is_current());
  EXPECT_GE(context->capabilities().max_texture_size, 2048);
  std::cout << "EGL platform " << context->platform_name() << ": "
            << context->platform_description() << "; " << context->gl_renderer() << "; "
            << context->gl_version() << "\n";
}

TEST(EglContext, UnknownPlatformFailsWithTheKnownNames) {
  EglContextOptions options;
  options.platform = "no-such-platform";
  auto context = EglContext::create(options);
  ASSERT_FALSE(context);
  EXPECT_NE(context.error().message.find("unknown EGL platform 'no-such-platform'"),
            std::string::npos)
      << context.error().message;
  EXPECT_NE(context.error().message.find("surfaceless"), std::string::npos)
      << context.error().message;
  EXPECT_EQ(context.error().code, RenderErrc::kUnknownBackend);
}

TEST(EglContext, EnvironmentForcesThePlatform) {
  ASSERT_EQ(setenv("CS_EGL_PLATFORM", "bogus", 1), 0);
  auto forced = EglContext::create();
  ASSERT_EQ(unsetenv("CS_EGL_PLATFORM"), 0);
  ASSERT_FALSE(forced);
  EXPECT_NE(forced.error().message.find("'bogus'"), std::string::npos) << forced.error().message;
  ASSERT_NE(shared_context(), nullptr);  // back to a working context for the other tests
}

TEST(EglContext, GbmOnAMissingNodeFailsCleanly) {
  EglContextOptions options;
  options.platform = "gbm";
  options.drm_device = "/nonexistent/renderD999";
  auto context = EglContext::create(options);
  ASSERT_FALSE(context);
  EXPECT_NE(context.error().message.find("gbm"), std::string::npos) << context.error().message;
  ASSERT_NE(shared_context(), nullptr);
}

TEST(EglContext, SurfacelessAndDevicePlatformsBothWorkOnMesa) {
  for (const char* name : {"surfaceless", "device"}) {
    EglContextOptions options;
    options.platform = name;
    auto context = EglContext::create(options);
    ASSERT_TRUE(context) << name << ": " << context.error().message;
    EXPECT_EQ((*context)->platform_name(), name);
    EXPECT_TRUE((*context)->is_current());
  }
  ASSERT_NE(shared_context(), nullptr);
}

TEST(EglContext, TwoContextsOnOneDisplayOutliveEachOther) {
  EglContextOptions options;
  options.platform = "surfaceless";
  auto first = EglContext::create(options);
  auto second = EglContext::create(options);
  ASSERT_TRUE(first && second) << (first ? "" : first.error().message)
                               << (second ? "" : second.error().message);
  first->reset();  // must not terminate the display under the second
  ASSERT_TRUE((*second)->make_current());
  auto fb = Framebuffer::create((*second)->capabilities(), {8, 8});
  ASSERT_TRUE(fb) << fb.error().message;
  fb->bind();
  glClearColor(0, 1, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  auto image = fb->read_color();
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->at<cv::Vec4b>(3, 3), cv::Vec4b(0, 255, 0, 255));
  second->reset();
  ASSERT_NE(shared_context(), nullptr);
}

// Draws `image` (texture unit 0) over the viewport; texture coordinate = (clip + 1) / 2, so
// t = 0 at the bottom of the viewport.
Expected<GlProgram> link_image_program() {
  return link_program(R"(#version 300 es
layout(location = 0) in vec3 position;
out vec2 st;
void main() { st = 0.5 * (position.xy + 1.0); gl_Position = vec4(position, 1.0); }
)",
                      R"(#version 300 es
precision highp float;
uniform sampler2D image;
in vec2 st;
out vec4 fragment;
void main() { fragment = texture(image, st); }
)");
}

TEST(GlResources, ShaderErrorsCarryTheLogAndNumberedSource) {
  ASSERT_NE(shared_context(), nullptr);
  auto program = link_program(kSolidVertex, "#version 300 es\nvoid main() { undefined_call(); }\n");
  ASSERT_FALSE(program);
  EXPECT_NE(program.error().message.find("fragment shader does not compile"), std::string::npos);
  EXPECT_NE(program.error().message.find("2: void main()"), std::string::npos)
      << program.error().message;
  auto good = link_program(kSolidVertex, kSolidFragment);
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_NE(good->get(), 0u);
}

TEST(GlResources, DepthTestKeepsTheNearerSurfaceAndRowZeroIsTheTop) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  auto fb = Framebuffer::create(context->capabilities(), {64, 32});
  ASSERT_TRUE(fb) << fb.error().message;
  auto program = link_program(kSolidVertex, kSolidFragment);
  ASSERT_TRUE(program) << program.error().message;
  fb->bind();
  glClearColor(1, 1, 1, 1);
  glClearDepthf(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  // Near red quad on the left half drawn first, far blue quad over everything after it.
  draw_triangles(program->get(), rect(-1, -1, 0, 1, -0.5f), {1, 0, 0, 1});
  draw_triangles(program->get(), rect(-1, -1, 1, 1, 0.5f), {0, 0, 1, 1});
  // Green strip on the top quarter (clip y > 0.5), nearest of all.
  draw_triangles(program->get(), rect(-1, 0.5f, 1, 1, -0.9f), {0, 1, 0, 1});
  glDisable(GL_DEPTH_TEST);
  auto image = fb->read_color();
  ASSERT_TRUE(image) << image.error().message;
  ASSERT_EQ(image->size(), cv::Size(64, 32));
  ASSERT_EQ(image->type(), CV_8UC4);
  const cv::Vec4b red(0, 0, 255, 255), blue(255, 0, 0, 255), green(0, 255, 0, 255);
  for (int row = 0; row < 32; ++row) {
    for (int col = 0; col < 64; ++col) {
      const cv::Vec4b expected = row < 8 ? green : col < 32 ? red : blue;
      ASSERT_EQ(image->at<cv::Vec4b>(row, col), expected) << "at row " << row << " col " << col;
    }
  }
  ASSERT_TRUE(check_gl_errors("depth test"));
}

TEST(GlResources, TextureRoundTripsPixelExactWithNearestSampling) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  cv::Mat image(3, 5, CV_8UC3);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(40 * c), static_cast<uchar>(80 * r),
                                            static_cast<uchar>(10 + r * 5 + c));
    }
  }
  auto texture = upload_texture(image, {.linear_filter = false});
  ASSERT_TRUE(texture) << texture.error().message;
  auto program = link_image_program();
  ASSERT_TRUE(program) << program.error().message;
  auto fb = Framebuffer::create(context->capabilities(), {5, 3, ColorFormat::kRGBA8, false});
  ASSERT_TRUE(fb) << fb.error().message;
  fb->bind();
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture->get());
  glUseProgram(program->get());
  glUniform1i(glGetUniformLocation(program->get(), "image"), 0);
  draw_triangles(program->get(), rect(-1, -1, 1, 1, 0), {0, 0, 0, 0});
  auto read = fb->read_color();
  ASSERT_TRUE(read) << read.error().message;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b want = image.at<cv::Vec3b>(r, c);
      EXPECT_EQ(read->at<cv::Vec4b>(r, c), cv::Vec4b(want[0], want[1], want[2], 255))
          << "row " << r << " col " << c;
    }
  }
}

TEST(GlResources, FourAndOneChannelTexturesKeepAlphaAndRed) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  auto program = link_image_program();
  ASSERT_TRUE(program) << program.error().message;
  cv::Mat bgra(2, 4, CV_8UC4), gray(2, 4, CV_8UC1);
  for (int i = 0; i < 8; ++i) {
    bgra.at<cv::Vec4b>(i / 4, i % 4) = cv::Vec4b(
        static_cast<uchar>(10 * i), 100, static_cast<uchar>(200 - i), static_cast<uchar>(30 * i));
    gray.at<uchar>(i / 4, i % 4) = static_cast<uchar>(255 - 20 * i);
  }
  auto fb = Framebuffer::create(context->capabilities(), {4, 2, ColorFormat::kRGBA8, false});
  ASSERT_TRUE(fb) << fb.error().message;
  for (const cv::Mat& image : {bgra, gray}) {
    auto texture = upload_texture(image, {.linear_filter = false});
    ASSERT_TRUE(texture) << texture.error().message;
    fb->bind();
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture->get());
    glUseProgram(program->get());
    glUniform1i(glGetUniformLocation(program->get(), "image"), 0);
    draw_triangles(program->get(), rect(-1, -1, 1, 1, 0), {0, 0, 0, 0});
    auto read = fb->read_color();
    ASSERT_TRUE(read) << read.error().message;
    for (int i = 0; i < 8; ++i) {
      const cv::Vec4b got = read->at<cv::Vec4b>(i / 4, i % 4);
      if (image.channels() == 4) {
        EXPECT_EQ(got, bgra.at<cv::Vec4b>(i / 4, i % 4)) << i;
      } else {  // R8 samples as (r, 0, 0, 1): red in OpenCV's third channel
        EXPECT_EQ(got, cv::Vec4b(0, 0, gray.at<uchar>(i / 4, i % 4), 255)) << i;
      }
    }
  }
}

TEST(GlResources, FloatTargetsAccumulateByAdditiveBlending) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  const GlCapabilities& caps = context->capabilities();
  ASSERT_TRUE(caps.color_buffer_float) << "llvmpipe offers EXT_color_buffer_float";
  auto program = link_program(kSolidVertex, kSolidFragment);
  ASSERT_TRUE(program) << program.error().message;
  for (ColorFormat format : {ColorFormat::kRGBA16F, ColorFormat::kRGBA32F}) {
    if (format == ColorFormat::kRGBA32F && !caps.float_blend) continue;
    auto fb = Framebuffer::create(caps, {16, 16, format, false});
    ASSERT_TRUE(fb) << fb.error().message;
    fb->bind();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    // Ten weighted colours: sums over 1 must not clamp.
    for (int i = 0; i < 10; ++i) {
      draw_triangles(program->get(), rect(-1, -1, 1, 1, 0), {0.25f, 0.5f, 2.0f, 1.0f});
    }
    glDisable(GL_BLEND);
    auto image = fb->read_color();
    ASSERT_TRUE(image) << image.error().message;
    ASSERT_EQ(image->type(), CV_32FC4);
    const cv::Vec4f px = image->at<cv::Vec4f>(7, 9);  // B G R A
    EXPECT_NEAR(px[2], 2.5f, 1e-3f);
    EXPECT_NEAR(px[1], 5.0f, 1e-3f);
    EXPECT_NEAR(px[0], 20.0f, 1e-2f);
    EXPECT_NEAR(px[3], 10.0f, 1e-3f);
  }
}

TEST(GlResources, MultisampledTargetsResolveToSmoothEdges) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  ASSERT_GE(context->capabilities().max_samples, 4);
  auto program = link_program(kSolidVertex, kSolidFragment);
  ASSERT_TRUE(program) << program.error().message;
  auto fb = Framebuffer::create(context->capabilities(), {32, 32, ColorFormat::kRGBA8, true, 4});
  ASSERT_TRUE(fb) << fb.error().message;
  fb->bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // A white triangle whose hypotenuse runs across the pixel grid diagonally.
  draw_triangles(program->get(), {-1, -1, 0, 1, -1, 0, -1, 1, 0}, {1, 1, 1, 1});
  auto image = fb->read_color();
  ASSERT_TRUE(image) << image.error().message;
  int partial = 0;
  for (int row = 0; row < 32; ++row) {
    for (int col = 0; col < 32; ++col) {
      const int v = image->at<cv::Vec4b>(row, col)[0];
      if (v > 10 && v < 245) ++partial;
    }
  }
  EXPECT_GE(partial, 16) << "the diagonal edge should be anti-aliased";
  EXPECT_EQ(image->at<cv::Vec4b>(31, 0)[0], 255);  // bottom-left corner inside
  EXPECT_EQ(image->at<cv::Vec4b>(0, 31)[0], 0);    // top-right corner outside
}

TEST(GlResources, BadFramebufferRequestsFailCleanly) {
  EglContext* context = shared_context();
  ASSERT_NE(context, nullptr);
  EXPECT_FALSE(Framebuffer::create(context->capabilities(), {0, 10}));
  EXPECT_FALSE(Framebuffer::create(context->capabilities(), {1 << 20, 4}));
  EXPECT_FALSE(Framebuffer::create(context->capabilities(), {8, 8, ColorFormat::kRGBA8, true, 64}));
  GlCapabilities no_float = context->capabilities();
  no_float.color_buffer_float = no_float.color_buffer_half_float = false;
  auto fb = Framebuffer::create(no_float, {8, 8, ColorFormat::kRGBA32F});
  ASSERT_FALSE(fb);
  EXPECT_NE(fb.error().message.find("EXT_color_buffer_float"), std::string::npos);
  EXPECT_FALSE(upload_texture(cv::Mat()));
  EXPECT_FALSE(upload_texture(cv::Mat(4, 4, CV_16UC3)));
  EXPECT_TRUE(check_gl_errors("bad requests"));
}

}  // namespace
}  // namespace cs::render
