// An offscreen OpenGL ES 3.0 context on EGL, with no window system and no display.
//
// The EGL display comes from a platform backend, registered by name:
//   "surfaceless"  EGL_MESA_platform_surfaceless (Mesa: a GPU render node, else llvmpipe);
//   "device"       EGL_EXT_platform_device over eglQueryDevicesEXT (NVIDIA's driver, Mesa);
//                  hardware devices are preferred to software ones;
//   "gbm"          EGL_KHR_platform_gbm on a DRM node (options.drm_device, default the first
//                  /dev/dri/renderD*). The kiosk's KMS scan-out will sit on this backend (a card
//                  node, a gbm_surface and a page-flip loop); that is not implemented yet, the
//                  backend renders offscreen like the others.
//   "auto"         the first of surfaceless, device, gbm that gives a context.
// The environment variable CS_EGL_PLATFORM, when set, replaces "auto" by the name it holds (so a
// kiosk or a test can force one backend, or a name that does not exist).
//
// All rendering is into framebuffer objects (render/gl_resources.h); the context has no default
// framebuffer. A context is made current on the thread that creates it; GL calls on another
// thread need make_current() there first. Failures are returned as messages, never thrown.
#pragma once

#include "render/expected.h"

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cs::render {

struct EglContextOptions {
  std::string platform = "auto";  // a registered platform name, or "auto"
  std::string drm_device;         // "gbm" only: DRM node path ("" = first render node)
  int gles_minor_version = 0;     // GLES 3.x requested (3.0 is what the code needs)
};

// What the context can render into, beyond GLES 3.0's guarantees.
struct GlCapabilities {
  bool color_buffer_float = false;       // EXT_color_buffer_float: RGBA16F/RGBA32F targets
  bool color_buffer_half_float = false;  // EXT_color_buffer_half_float: RGBA16F targets
  bool float_blend = false;              // EXT_float_blend: blending into RGBA32F targets
  int max_samples = 0;                   // GL_MAX_SAMPLES (multisampled renderbuffers)
  int max_texture_size = 0;
  int max_renderbuffer_size = 0;
};

// One EGL display obtained from a platform. Shared by the contexts on it; eglTerminate runs when
// the last of them goes.
class EglPlatform {
 public:
  virtual ~EglPlatform() = default;
  virtual std::string_view name() const = 0;
  // An initialised EGLDisplay (void* so that this header does not pull in EGL's).
  virtual void* display() const = 0;
  // Human-readable description of what backs it (device, driver), for logs.
  virtual std::string description() const = 0;
};

using EglPlatformFactory =
    std::function<Expected<std::shared_ptr<EglPlatform>>(const EglContextOptions&)>;

// Registry of platforms. The three built-in ones are always registered. A name is registered
// once: false for an empty name or factory, or a name already there (the first stays).
bool register_egl_platform(const std::string& name, EglPlatformFactory factory);
std::vector<std::string> egl_platforms();

class EglContext {
 public:
  // Creates a GLES 3 context on the platform named by options (see above) and makes it current
  // on the calling thread. The error names the platforms tried and why each failed.
  static Expected<std::unique_ptr<EglContext>> create(const EglContextOptions& options = {});

  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread.
  Status make_current() const;
  bool is_current() const;

  std::string_view platform_name() const;
  std::string platform_description() const;
  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", and GL_VERSION.
  const std::string& gl_renderer() const { return renderer_; }
  const std::string& gl_version() const { return version_; }
  int gles_major_version() const { return major_; }
  int gles_minor_version() const { return minor_; }
  bool has_gl_extension(std::string_view name) const;
  const GlCapabilities& capabilities() const { return capabilities_; }

 private:
  EglContext() = default;
  std::shared_ptr<EglPlatform> platform_;
  void* context_ = nullptr;              // EGLContext
  std::vector<std::string> extensions_;  // sorted
  std::string renderer_;
  std::string version_;
  GlCapabilities capabilities_;
  int major_ = 0;
  int minor_ = 0;
};

}  // namespace cs::render
