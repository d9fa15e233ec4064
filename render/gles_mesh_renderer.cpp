#include "render/gles_mesh_renderer.h"

#include "pipeline/core/mesh.h"
#include "render/gl_resources.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

namespace cs::render {
namespace {

constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec3 position;  // drawing frame, pixels
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat3 rotation;       // drawing frame -> view frame
uniform vec3 pivot;
uniform vec2 pivot_pixel;    // output pixels, y down
uniform vec2 image_size;
uniform float scale;
uniform float distance;      // 0: orthographic
uniform vec2 depth_map;      // clip z = depth_map.x * q.z + depth_map.y
out vec2 v_uv;
out vec3 v_normal;
void main() {
  vec3 q = rotation * (position - pivot);
  float w = distance > 0.0 ? (distance - q.z) / distance : 1.0;
  // Output position (x, y down) = pivot_pixel + scale * (q.x, -q.y) / w, in clip coordinates.
  float cx = 2.0 * (scale * q.x + pivot_pixel.x * w) / image_size.x - w;
  float cy = w - 2.0 * (pivot_pixel.y * w - scale * q.y) / image_size.y;
  gl_Position = vec4(cx, cy, depth_map.x * q.z + depth_map.y, w);
  v_uv = uv;
  v_normal = rotation * normal;
}
)";

constexpr const char* kFragmentShader = R"(#version 300 es
precision highp float;
uniform sampler2D albedo;
uniform bool textured;
uniform vec3 flat_colour;  // RGB
uniform bool headlight;
uniform float ambient;
uniform vec3 light;        // view frame, unit
in vec2 v_uv;
in vec3 v_normal;
out vec4 fragment;
void main() {
  vec3 colour = textured ? texture(albedo, v_uv).rgb : flat_colour;
  if (headlight) {
    vec3 n = normalize(gl_FrontFacing ? v_normal : -v_normal);
    colour *= ambient + (1.0 - ambient) * max(dot(n, light), 0.0);
  }
  fragment = vec4(colour, 1.0);
}
)";

struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
};

class GlesMeshRenderer final : public MeshRenderer {
 public:
  static PipelineExpected<std::unique_ptr<MeshRenderer>> create(const EglContextOptions& options) {
    auto context = EglContext::create(options);
    if (!context) return pipeline_error(PipelineErrc::kUnavailable, context.error().message);
    auto program = link_program(kVertexShader, kFragmentShader);
    if (!program) return pipeline_error(PipelineErrc::kUnavailable, program.error().message);
    std::unique_ptr<GlesMeshRenderer> renderer(new GlesMeshRenderer);
    renderer->context_ = std::move(*context);
    renderer->program_ = std::move(*program);
    return std::unique_ptr<MeshRenderer>(std::move(renderer));
  }

  ~GlesMeshRenderer() override {
    // GL names are deleted in this context, then the context goes. Without it current, deleting
    // would hit whichever context is, so the names are left to the context's destruction.
    if (context_ && context_->make_current()) {
      framebuffer_.reset();
      program_.reset();
    } else {
      if (framebuffer_) framebuffer_->abandon();
      program_.release();
    }
  }

  std::string_view backend() const override { return "egl"; }

  std::vector<PipelineExpected<MeshRender>> render(const TexturedMesh& mesh,
                                                   const std::vector<MeshCamera>& cameras,
                                                   const MeshRenderOptions& options) override {
    auto fail_all = [&](PipelineErrc code, const std::string& why) {
      return std::vector<PipelineExpected<MeshRender>>(cameras.size(), pipeline_error(code, why));
    };
    if (std::string why = check_renderable(mesh); !why.empty()) {
      return fail_all(PipelineErrc::kInvalidInput, why);
    }
    if (Status s = context_->make_current(); !s) {
      return fail_all(PipelineErrc::kRender, s.error().message);
    }

    const bool textured = !mesh.texture.empty();
    GlVertexArray vao = make_vertex_array();
    GlBuffer vbo = make_buffer();
    GlBuffer ibo = make_buffer();
    const GLsizei index_count = upload_vertices(mesh, textured, vao, vbo, ibo);
    std::optional<GlTexture> texture;
    if (textured) {
      auto uploaded = upload_texture(mesh.texture, {.linear_filter = true, .mipmaps = true});
      if (!uploaded) return fail_all(PipelineErrc::kRender, uploaded.error().message);
      texture = std::move(*uploaded);
    }

    std::vector<PipelineExpected<MeshRender>> results;
    results.reserve(cameras.size());
    for (const MeshCamera& camera : cameras) {
      results.push_back(render_view(mesh, camera, options, textured, vao, index_count, texture));
    }
    glBindVertexArray(0);
    glBindTexture(GL_TEXTURE_2D, 0);
    return results;
  }

 private:
  GlesMeshRenderer() = default;

  // One GL vertex per distinct (position, uv) corner pair, so that vertices are shaded once
  // however many faces share them; UV seams split. Returns the index count.
  static GLsizei upload_vertices(const TexturedMesh& mesh, bool textured, const GlVertexArray& vao,
                                 const GlBuffer& vbo, const GlBuffer& ibo) {
    Eigen::MatrixX3d normals;
    Eigen::VectorXd areas;
    vertex_normals_and_areas(mesh.mesh.V, mesh.mesh.F, normals, areas);
    const Eigen::Index nf = mesh.mesh.F.rows();
    std::vector<std::uint64_t> keys(static_cast<size_t>(nf * 3));
    for (Eigen::Index f = 0; f < nf; ++f) {
      for (int k = 0; k < 3; ++k) {
        const auto v = static_cast<std::uint64_t>(mesh.mesh.F(f, k));
        const auto t = textured ? static_cast<std::uint64_t>(mesh.face_uv(f, k)) : 0u;
        keys[static_cast<size_t>(3 * f + k)] = (v << 32) | t;
      }
    }
    std::vector<std::uint64_t> unique_keys = keys;
    std::sort(unique_keys.begin(), unique_keys.end());
    unique_keys.erase(std::unique(unique_keys.begin(), unique_keys.end()), unique_keys.end());
    std::vector<Vertex> vertices(unique_keys.size());
    for (size_t i = 0; i < unique_keys.size(); ++i) {
      const auto v = static_cast<Eigen::Index>(unique_keys[i] >> 32);
      const auto t = static_cast<Eigen::Index>(unique_keys[i] & 0xffffffffu);
      Vertex& out = vertices[i];
      for (int d = 0; d < 3; ++d) {
        out.position[d] = static_cast<float>(mesh.mesh.V(v, d));
        out.normal[d] = static_cast<float>(normals(v, d));
      }
      out.uv[0] = textured ? static_cast<float>(mesh.uv(t, 0)) : 0.0f;
      out.uv[1] = textured ? static_cast<float>(mesh.uv(t, 1)) : 0.0f;
    }
    std::vector<GLuint> indices(keys.size());
    for (size_t i = 0; i < keys.size(); ++i) {
      indices[i] = static_cast<GLuint>(
          std::lower_bound(unique_keys.begin(), unique_keys.end(), keys[i]) - unique_keys.begin());
    }
    glBindVertexArray(vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                 vertices.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo.get());  // recorded in the vertex array
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(GLuint)),
                 indices.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(Vertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(Vertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(Vertex, uv)));
    return static_cast<GLsizei>(indices.size());
  }

  PipelineExpected<MeshRender> render_view(const TexturedMesh& mesh, const MeshCamera& camera,
                                           const MeshRenderOptions& options, bool textured,
                                           const GlVertexArray& vao, GLsizei index_count,
                                           const std::optional<GlTexture>& texture) {
    const cv::Size size = camera.image_size;
    const int limit = std::min(context_->capabilities().max_renderbuffer_size,
                               context_->capabilities().max_texture_size);
    if (size.width <= 0 || size.height <= 0 || size.width > limit || size.height > limit) {
      return pipeline_error(PipelineErrc::kInvalidInput,
                            "output size " + std::to_string(size.width) + " x " +
                                std::to_string(size.height) + " is outside 1.." +
                                std::to_string(limit));
    }
    if (!camera.rotation.allFinite() || !camera.pivot.allFinite() ||
        !camera.pivot_pixel.allFinite() || !std::isfinite(camera.scale) || camera.scale <= 0 ||
        !std::isfinite(camera.perspective_distance) || camera.perspective_distance < 0) {
      return pipeline_error(PipelineErrc::kInvalidInput,
                            "the camera has non-finite or non-positive parameters");
    }
    // Depth range of this view, padded so the extreme vertices are not clipped.
    double z0 = std::numeric_limits<double>::infinity(), z1 = -z0;
    const Eigen::Matrix3d& R = camera.rotation;
    for (Eigen::Index v = 0; v < mesh.mesh.V.rows(); ++v) {
      const double z = R.row(2).dot(mesh.mesh.V.row(v).transpose() - camera.pivot);
      z0 = std::min(z0, z);
      z1 = std::max(z1, z);
    }
    const double pad = 0.01 * std::max(z1 - z0, 1.0);
    z0 -= pad;
    z1 += pad;
    const double d = camera.perspective_distance;
    if (d > 0 && d <= z1) {
      return pipeline_error(PipelineErrc::kInvalidInput,
                            "the perspective camera is inside the mesh (distance " +
                                std::to_string(d) + " <= nearest depth " + std::to_string(z1) +
                                ")");
    }
    auto w_at = [d](double z) { return d > 0 ? (d - z) / d : 1.0; };
    // Clip z = a q.z + b with z/w = -1 at the nearest depth z1 and +1 at the farthest z0.
    const double a = -(w_at(z1) + w_at(z0)) / (z1 - z0);
    const double b = w_at(z0) - a * z0;

    const int samples =
        options.samples > 1 ? std::min(options.samples, context_->capabilities().max_samples) : 0;
    if (!framebuffer_ || framebuffer_->spec().width != size.width ||
        framebuffer_->spec().height != size.height || framebuffer_->spec().samples != samples) {
      framebuffer_.reset();
      auto fb = Framebuffer::create(context_->capabilities(),
                                    {size.width, size.height, ColorFormat::kRGBA8, true, samples});
      if (!fb) return pipeline_error(PipelineErrc::kRender, fb.error().message);
      framebuffer_ = std::move(*fb);
    }
    framebuffer_->bind();
    const cv::Scalar& bg = options.background;
    glClearColor(static_cast<float>(bg[2] / 255.0), static_cast<float>(bg[1] / 255.0),
                 static_cast<float>(bg[0] / 255.0), 0.0f);
    glClearDepthf(1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);

    const GLuint p = program_.get();
    glUseProgram(p);
    const Eigen::Matrix3f Rf = R.cast<float>();
    glUniformMatrix3fv(glGetUniformLocation(p, "rotation"), 1, GL_FALSE,
                       Rf.data());  // column-major
    glUniform3f(glGetUniformLocation(p, "pivot"), static_cast<float>(camera.pivot.x()),
                static_cast<float>(camera.pivot.y()), static_cast<float>(camera.pivot.z()));
    glUniform2f(glGetUniformLocation(p, "pivot_pixel"), static_cast<float>(camera.pivot_pixel.x()),
                static_cast<float>(camera.pivot_pixel.y()));
    glUniform2f(glGetUniformLocation(p, "image_size"), static_cast<float>(size.width),
                static_cast<float>(size.height));
    glUniform1f(glGetUniformLocation(p, "scale"), static_cast<float>(camera.scale));
    glUniform1f(glGetUniformLocation(p, "distance"), static_cast<float>(d));
    glUniform2f(glGetUniformLocation(p, "depth_map"), static_cast<float>(a), static_cast<float>(b));
    glUniform1i(glGetUniformLocation(p, "textured"), textured ? 1 : 0);
    const cv::Scalar& flat = options.untextured_colour;
    glUniform3f(glGetUniformLocation(p, "flat_colour"), static_cast<float>(flat[2] / 255.0),
                static_cast<float>(flat[1] / 255.0), static_cast<float>(flat[0] / 255.0));
    glUniform1i(glGetUniformLocation(p, "headlight"),
                options.shading == MeshShading::kHeadlight ? 1 : 0);
    glUniform1f(glGetUniformLocation(p, "ambient"),
                static_cast<float>(std::clamp(options.ambient, 0.0, 1.0)));
    // Just above and left of the camera, so that round shapes read as round.
    const Eigen::Vector3f light = Eigen::Vector3f(-0.25f, 0.4f, 1.0f).normalized();
    glUniform3f(glGetUniformLocation(p, "light"), light.x(), light.y(), light.z());
    glUniform1i(glGetUniformLocation(p, "albedo"), 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture ? texture->get() : 0);

    glBindVertexArray(vao.get());
    glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
    glDisable(GL_DEPTH_TEST);

    auto image = framebuffer_->read_color();
    if (!image) return pipeline_error(PipelineErrc::kRender, image.error().message);
    MeshRender result;
    result.image = std::move(*image);
    cv::extractChannel(result.image, result.mask, 3);
    cv::threshold(result.mask, result.mask, 127, 255, cv::THRESH_BINARY);
    if (Status s = check_gl_errors("mesh render"); !s) {
      return pipeline_error(PipelineErrc::kRender, s.error().message);
    }
    return result;
  }

  std::unique_ptr<EglContext> context_;
  GlProgram program_;
  std::optional<Framebuffer> framebuffer_;  // reused while the size stays the same
};

}  // namespace

PipelineExpected<std::unique_ptr<MeshRenderer>> make_gles_mesh_renderer(
    const EglContextOptions& context) {
  return GlesMeshRenderer::create(context);
}

void register_mesh_renderers() {
  register_mesh_renderer("egl", [] { return make_gles_mesh_renderer(EglContextOptions{}); });
}

}  // namespace cs::render
