#include "render/gl_resources.h"

#include <opencv2/imgproc.hpp>

#include <sstream>

namespace cs::render {
namespace {

const char* gl_error_name(GLenum code) {
  switch (code) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}

const char* stage_name(GLenum stage) {
  switch (stage) {
    case GL_VERTEX_SHADER:
      return "vertex";
    case GL_FRAGMENT_SHADER:
      return "fragment";
    default:
      return "unknown-stage";
  }
}

std::string numbered(std::string_view source) {
  std::ostringstream out;
  int line = 1;
  size_t start = 0;
  while (start <= source.size()) {
    const size_t end = source.find('\n', start);
    out << line++ << ": " << source.substr(start, end - start) << '\n';
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out.str();
}

std::string shader_log(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, length, nullptr, log.data());
  return log.c_str();
}

std::string program_log(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, length, nullptr, log.data());
  return log.c_str();
}

const char* framebuffer_status_name(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "incomplete attachment";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "missing attachment";
    case GL_FRAMEBUFFER_INCOMPLETE_DIMENSIONS:
      return "incomplete dimensions";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "unsupported format combination";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "incomplete multisample";
    default:
      return "incomplete";
  }
}

GLenum internal_format(ColorFormat format) {
  switch (format) {
    case ColorFormat::kRGBA16F:
      return GL_RGBA16F;
    case ColorFormat::kRGBA32F:
      return GL_RGBA32F;
    case ColorFormat::kRGBA8:
      break;
  }
  return GL_RGBA8;
}

}  // namespace

GlBuffer make_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return GlBuffer(id);
}

GlTexture make_texture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  return GlTexture(id);
}

GlVertexArray make_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return GlVertexArray(id);
}

Status check_gl_errors(std::string_view where) {
  std::string errors;
  for (int i = 0; i < 16; ++i) {  // a lost context can report errors forever
    const GLenum code = glGetError();
    if (code == GL_NO_ERROR) break;
    errors += (errors.empty() ? "" : ", ") + std::string(gl_error_name(code));
  }
  if (errors.empty()) return {};
  return Unexpected(Error{RenderErrc::kGl, std::string(where) + ": " + errors});
}

Expected<GlShader> compile_shader(GLenum stage, std::string_view source) {
  GlShader shader(glCreateShader(stage));
  if (!shader) {
    return Unexpected(Error{RenderErrc::kShader,
                            std::string("glCreateShader(") + stage_name(stage) + ") failed"});
  }
  const GLchar* text = source.data();
  const GLint length = static_cast<GLint>(source.size());
  glShaderSource(shader.get(), 1, &text, &length);
  glCompileShader(shader.get());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    return Unexpected(
        Error{RenderErrc::kShader, std::string(stage_name(stage)) + " shader does not compile:\n" +
                                       shader_log(shader.get()) + "\n" + numbered(source)});
  }
  return shader;
}

Expected<GlProgram> link_program(std::string_view vertex_source, std::string_view fragment_source) {
  auto vertex = compile_shader(GL_VERTEX_SHADER, vertex_source);
  if (!vertex) return Unexpected(vertex.error());
  auto fragment = compile_shader(GL_FRAGMENT_SHADER, fragment_source);
  if (!fragment) return Unexpected(fragment.error());
  GlProgram program(glCreateProgram());
  if (!program) return Unexpected(Error{RenderErrc::kShader, "glCreateProgram failed"});
  glAttachShader(program.get(), vertex->get());
  glAttachShader(program.get(), fragment->get());
  glLinkProgram(program.get());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    return Unexpected(
        Error{RenderErrc::kShader, "program does not link:\n" + program_log(program.get())});
  }
  glDetachShader(program.get(), vertex->get());
  glDetachShader(program.get(), fragment->get());
  return program;
}

Expected<GlTexture> upload_texture(const cv::Mat& image, const TextureOptions& options) {
  if (image.empty() || image.dims != 2) {
    return Unexpected(Error{RenderErrc::kInvalidArgument, "upload_texture: empty image"});
  }
  const int channels = image.channels();
  const int depth = image.depth();
  if ((depth != CV_8U && depth != CV_32F) || (channels != 1 && channels != 3 && channels != 4)) {
    return Unexpected(Error{RenderErrc::kUnsupported,
                            "upload_texture: wants 8-bit or float images with 1, 3 or 4 channels"});
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (image.cols > max_size || image.rows > max_size) {
    return Unexpected(Error{RenderErrc::kUnsupported,
                            "upload_texture: " + std::to_string(image.cols) + " x " +
                                std::to_string(image.rows) +
                                " is larger than GL_MAX_TEXTURE_SIZE " + std::to_string(max_size)});
  }
  // 8-bit colour goes up as RGBA (what the GL stores anyway; uploads skip a conversion).
  const bool is_float = depth == CV_32F;
  cv::Mat rgb;
  if (channels == 3) {
    cv::cvtColor(image, rgb, is_float ? cv::COLOR_BGR2RGB : cv::COLOR_BGR2RGBA);
  } else if (channels == 4) {
    cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGBA);
  } else {
    rgb = image;
  }
  cv::Mat level;
  cv::flip(rgb, level, 0);  // GL's first row is t = 0, the image's bottom

  const int uploaded_channels = rgb.channels();
  const GLenum format = uploaded_channels == 1 ? GL_RED : uploaded_channels == 3 ? GL_RGB : GL_RGBA;
  const GLenum internal = is_float ? (uploaded_channels == 1   ? GL_R32F
                                      : uploaded_channels == 3 ? GL_RGB32F
                                                               : GL_RGBA32F)
                                   : (uploaded_channels == 1 ? GL_R8 : GL_RGBA8);
  GlTexture texture = make_texture();
  glBindTexture(GL_TEXTURE_2D, texture.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const bool mipmaps = options.mipmaps && !is_float;
  // Mipmaps are box-filtered here (cv::INTER_AREA, GL's level sizes): on llvmpipe the upload of
  // a 1024^2 texture took ~80 ms this way against ~220 ms with glGenerateMipmap.
  int levels = 1;
  if (mipmaps) {
    for (int w = level.cols, h = level.rows; w > 1 || h > 1;
         w = std::max(1, w / 2), h = std::max(1, h / 2)) {
      ++levels;
    }
  }
  glTexStorage2D(GL_TEXTURE_2D, levels, internal, level.cols, level.rows);  // allocated once
  for (int lod = 0; lod < levels; ++lod) {
    if (lod > 0) {
      cv::Mat next;
      cv::resize(level, next, cv::Size(std::max(1, level.cols / 2), std::max(1, level.rows / 2)), 0,
                 0, cv::INTER_AREA);
      level = next;
    }
    if (!level.isContinuous()) level = level.clone();
    glTexSubImage2D(GL_TEXTURE_2D, lod, 0, 0, level.cols, level.rows, format,
                    is_float ? GL_FLOAT : GL_UNSIGNED_BYTE, level.data);
  }
  const GLint mag = options.linear_filter ? GL_LINEAR : GL_NEAREST;
  const GLint min =
      mipmaps ? (options.linear_filter ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST) : mag;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, static_cast<GLint>(options.wrap));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, static_cast<GLint>(options.wrap));
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (Status s = check_gl_errors("upload_texture"); !s) return Unexpected(s.error());
  return texture;
}

Expected<Framebuffer> Framebuffer::create(const GlCapabilities& caps, const FramebufferSpec& spec) {
  if (spec.width <= 0 || spec.height <= 0) {
    return Unexpected(
        Error{RenderErrc::kInvalidArgument, "framebuffer: size " + std::to_string(spec.width) +
                                                " x " + std::to_string(spec.height) + " is empty"});
  }
  if (spec.width > caps.max_renderbuffer_size || spec.height > caps.max_renderbuffer_size ||
      spec.width > caps.max_texture_size || spec.height > caps.max_texture_size) {
    return Unexpected(Error{RenderErrc::kUnsupported, "framebuffer: " + std::to_string(spec.width) +
                                                          " x " + std::to_string(spec.height) +
                                                          " is over the GL size limit"});
  }
  if (spec.color == ColorFormat::kRGBA32F && !caps.color_buffer_float) {
    return Unexpected(Error{RenderErrc::kUnsupported,
                            "framebuffer: RGBA32F targets need GL_EXT_color_buffer_float"});
  }
  if (spec.color == ColorFormat::kRGBA16F && !caps.color_buffer_half_float) {
    return Unexpected(Error{RenderErrc::kUnsupported,
                            "framebuffer: RGBA16F targets need GL_EXT_color_buffer_(half_)float"});
  }
  const GLenum internal = internal_format(spec.color);
  const bool multisampled = spec.samples > 1;
  if (multisampled) {
    GLint format_samples = 0;
    glGetInternalformativ(GL_RENDERBUFFER, internal, GL_SAMPLES, 1, &format_samples);
    if (spec.samples > caps.max_samples || spec.samples > format_samples) {
      return Unexpected(
          Error{RenderErrc::kUnsupported, "framebuffer: " + std::to_string(spec.samples) +
                                              " samples asked, this format allows " +
                                              std::to_string(format_samples)});
    }
  }

  Framebuffer fb;
  fb.spec_ = spec;
  // The single-sampled colour texture: the render target itself or the resolve target.
  fb.color_texture_ = make_texture();
  glBindTexture(GL_TEXTURE_2D, fb.color_texture_.get());
  glTexStorage2D(GL_TEXTURE_2D, 1, internal, spec.width, spec.height);
  const GLint filter = spec.color == ColorFormat::kRGBA32F ? GL_NEAREST : GL_LINEAR;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

  GLuint id = 0;
  glGenFramebuffers(1, &id);
  fb.fbo_ = GlFramebuffer(id);
  glBindFramebuffer(GL_FRAMEBUFFER, id);
  if (multisampled) {
    glGenRenderbuffers(1, &id);
    fb.color_multisampled_ = GlRenderbuffer(id);
    glBindRenderbuffer(GL_RENDERBUFFER, id);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, spec.samples, internal, spec.width,
                                     spec.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, id);
  } else {
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                           fb.color_texture_.get(), 0);
  }
  if (spec.depth) {
    glGenRenderbuffers(1, &id);
    fb.depth_ = GlRenderbuffer(id);
    glBindRenderbuffer(GL_RENDERBUFFER, id);
    if (multisampled) {
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, spec.samples, GL_DEPTH_COMPONENT24,
                                       spec.width, spec.height);
    } else {
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, spec.width, spec.height);
    }
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, id);
  }
  GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return Unexpected(Error{RenderErrc::kResource,
                            std::string("framebuffer: ") + framebuffer_status_name(status)});
  }
  if (multisampled) {
    glGenFramebuffers(1, &id);
    fb.resolve_fbo_ = GlFramebuffer(id);
    glBindFramebuffer(GL_FRAMEBUFFER, id);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                           fb.color_texture_.get(), 0);
    status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      return Unexpected(Error{RenderErrc::kResource, std::string("framebuffer (resolve): ") +
                                                         framebuffer_status_name(status)});
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fb.fbo_.get());
  if (Status s = check_gl_errors("framebuffer"); !s) return Unexpected(s.error());
  return fb;
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  glViewport(0, 0, spec_.width, spec_.height);
}

Status Framebuffer::resolve() const {
  if (!resolve_fbo_) return {};
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_.get());
  glBlitFramebuffer(0, 0, spec_.width, spec_.height, 0, 0, spec_.width, spec_.height,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  return check_gl_errors("framebuffer resolve");
}

GLuint Framebuffer::color_texture() const { return color_texture_.get(); }

void Framebuffer::abandon() {
  fbo_.release();
  color_texture_.release();
  color_multisampled_.release();
  depth_.release();
  resolve_fbo_.release();
}

Expected<cv::Mat> Framebuffer::read_color() const {
  if (Status s = resolve(); !s) return Unexpected(s.error());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_ ? resolve_fbo_.get() : fbo_.get());
  const bool is_float = spec_.color != ColorFormat::kRGBA8;
  cv::Mat rgba(spec_.height, spec_.width, is_float ? CV_32FC4 : CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, spec_.width, spec_.height, GL_RGBA, is_float ? GL_FLOAT : GL_UNSIGNED_BYTE,
               rgba.data);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  if (Status s = check_gl_errors("glReadPixels"); !s) return Unexpected(s.error());
  cv::Mat flipped, bgra;
  cv::flip(rgba, flipped, 0);
  cv::cvtColor(flipped, bgra, cv::COLOR_RGBA2BGRA);
  return bgra;
}

}  // namespace cs::render
