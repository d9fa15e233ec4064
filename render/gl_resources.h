// GLES 3 helpers on a current EglContext: owners for GL object names, shader compile/link with
// the driver's log, textures from cv::Mat, framebuffer objects (RGBA8, RGBA16F, RGBA32F; optional
// depth and multisampling) and readback into cv::Mat.
//
// Conventions: images are OpenCV's (row 0 at the top, B G R A channel order). Textures are
// uploaded flipped so that texture coordinate (0,0) is the image's bottom-left corner (the
// OBJ/OpenGL convention of cs::TexturedMesh::uv), and readback flips back, so a framebuffer read
// gives row 0 = the top of the viewport. Every call needs the owning context current on the
// calling thread, including the destructors of the owners below.
#pragma once

#include "render/egl_context.h"
#include "render/expected.h"

#include <GLES3/gl3.h>

#include <opencv2/core.hpp>

#include <string>
#include <string_view>
#include <utility>

namespace cs::render {

namespace detail {
inline void delete_buffer(GLuint n) { glDeleteBuffers(1, &n); }
inline void delete_texture(GLuint n) { glDeleteTextures(1, &n); }
inline void delete_framebuffer(GLuint n) { glDeleteFramebuffers(1, &n); }
inline void delete_renderbuffer(GLuint n) { glDeleteRenderbuffers(1, &n); }
inline void delete_vertex_array(GLuint n) { glDeleteVertexArrays(1, &n); }
inline void delete_shader(GLuint n) { glDeleteShader(n); }
inline void delete_program(GLuint n) { glDeleteProgram(n); }
}  // namespace detail

// Move-only owner of one GL object name (0 = none).
template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint id) : id_(id) {}
  ~GlName() { reset(); }
  GlName(GlName&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  GlName& operator=(GlName&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;

  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  // Gives the name up without deleting it (when its context cannot be made current).
  GLuint release() { return std::exchange(id_, 0); }
  void reset() {
    if (id_ != 0) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

using GlBuffer = GlName<detail::delete_buffer>;
using GlTexture = GlName<detail::delete_texture>;
using GlFramebuffer = GlName<detail::delete_framebuffer>;
using GlRenderbuffer = GlName<detail::delete_renderbuffer>;
using GlVertexArray = GlName<detail::delete_vertex_array>;
using GlShader = GlName<detail::delete_shader>;
using GlProgram = GlName<detail::delete_program>;

GlBuffer make_buffer();
GlTexture make_texture();
GlVertexArray make_vertex_array();

// Takes every pending GL error; an error naming them and `where` if there were any.
Status check_gl_errors(std::string_view where);

// Compiles one shader stage (GL_VERTEX_SHADER or GL_FRAGMENT_SHADER). The error holds the
// driver's info log and the source with line numbers.
Expected<GlShader> compile_shader(GLenum stage, std::string_view source);

// Compiles and links a vertex + fragment program; errors as for compile_shader, or the link log.
Expected<GlProgram> link_program(std::string_view vertex_source, std::string_view fragment_source);

struct TextureOptions {
  bool linear_filter = true;  // GL_LINEAR, else GL_NEAREST
  bool mipmaps = false;       // build mipmaps, trilinear minification (8-bit images only)
  GLenum wrap = GL_CLAMP_TO_EDGE;
};

// A 2D texture from an image: CV_8UC1 becomes R8, CV_8UC3/4 (BGR/BGRA order) RGBA8 (alpha 1 for
// three channels), CV_32FC1/3/4 R32F/RGB32F/RGBA32F (float textures filter linearly only with
// OES_texture_float_linear, and get no mipmaps). Row 0 of the image lands at t = 1 (see the
// conventions above).
Expected<GlTexture> upload_texture(const cv::Mat& image, const TextureOptions& options = {});

enum class ColorFormat { kRGBA8, kRGBA16F, kRGBA32F };

struct FramebufferSpec {
  int width = 0;
  int height = 0;
  ColorFormat color = ColorFormat::kRGBA8;
  bool depth = true;  // a 24-bit depth buffer
  int samples = 0;    // 0: single-sampled; n > 1: multisampled renderbuffers, resolved on read
};

// An offscreen render target. Single-sampled targets render into a texture (color_texture()) that
// a later pass can sample; multisampled ones render into renderbuffers and are resolved into such
// a texture by resolve() (read_color() resolves itself).
class Framebuffer {
 public:
  // Checks the format against `caps` (float targets need EXT_color_buffer_float, RGBA16F also
  // EXT_color_buffer_half_float) and the size and samples against the limits.
  static Expected<Framebuffer> create(const GlCapabilities& caps, const FramebufferSpec& spec);

  Framebuffer(Framebuffer&&) noexcept = default;
  Framebuffer& operator=(Framebuffer&&) noexcept = default;

  const FramebufferSpec& spec() const { return spec_; }
  GLuint id() const { return fbo_.get(); }
  // Binds it as GL_FRAMEBUFFER and sets the viewport to all of it.
  void bind() const;
  // Multisampled targets: blits into the single-sampled colour texture. No-op otherwise.
  Status resolve() const;
  // The single-sampled colour texture (call resolve() first when multisampled).
  GLuint color_texture() const;
  // Width x height, row 0 at the top, B G R A order: CV_8UC4 for RGBA8, CV_32FC4 for the float
  // formats. Leaves the framebuffer bound.
  Expected<cv::Mat> read_color() const;
  // Gives up every GL name without deleting them (when the context cannot be made current).
  void abandon();

 private:
  Framebuffer() = default;
  FramebufferSpec spec_;
  GlFramebuffer fbo_;
  GlTexture color_texture_;  // single-sampled colour (or the resolve target)
  GlRenderbuffer color_multisampled_;
  GlRenderbuffer depth_;
  GlFramebuffer resolve_fbo_;  // multisampled only: holds color_texture_
};

}  // namespace cs::render
