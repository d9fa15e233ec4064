#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <fcntl.h>
#include <gbm.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

namespace cs::render {
namespace {

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default: {
      std::ostringstream s;
      s << "EGL error 0x" << std::hex << code;
      return s.str();
    }
  }
}

std::string last_egl_error() { return egl_error_name(eglGetError()); }

// True when the space-separated extension list holds `name` as a whole word.
bool extension_listed(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const size_t end = rest.find(' ');
    if (rest.substr(0, end) == name) return true;
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return false;
}

// nullptr when EGL has no vendor library at all, or lacks client extensions.
const char* client_extensions() { return eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS); }

// An initialised display plus what must be released after eglTerminate.
class DisplayPlatform final : public EglPlatform {
 public:
  DisplayPlatform(std::string name, EGLDisplay display, std::string description,
                  gbm_device* gbm = nullptr, int drm_fd = -1)
      : name_(std::move(name)),
        display_(display),
        description_(std::move(description)),
        gbm_(gbm),
        drm_fd_(drm_fd) {}
  ~DisplayPlatform() override {
    if (display_ != EGL_NO_DISPLAY) eglTerminate(display_);
    if (gbm_ != nullptr) gbm_device_destroy(gbm_);
    if (drm_fd_ >= 0) ::close(drm_fd_);
  }
  std::string_view name() const override { return name_; }
  void* display() const override { return display_; }
  std::string description() const override { return description_; }

 private:
  std::string name_;
  EGLDisplay display_;
  std::string description_;
  gbm_device* gbm_;
  int drm_fd_;
};

// eglInitialize on a platform display, with the version in the description.
Expected<std::string> initialise(EGLDisplay display, const std::string& what) {
  if (display == EGL_NO_DISPLAY)
    return Unexpected(
        Error{RenderErrc::kNoDevice, "no " + what + " display (" + last_egl_error() + ")"});
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    return Unexpected(Error{RenderErrc::kContext, "eglInitialize failed on the " + what +
                                                      " display (" + last_egl_error() + ")"});
  }
  const char* vendor = eglQueryString(display, EGL_VENDOR);
  return what + ", EGL " + std::to_string(major) + "." + std::to_string(minor) + " (" +
         (vendor ? vendor : "unknown vendor") + ")";
}

Expected<std::shared_ptr<EglPlatform>> make_surfaceless(const EglContextOptions&) {
  if (!extension_listed(client_extensions(), "EGL_MESA_platform_surfaceless")) {
    return Unexpected(
        Error{RenderErrc::kUnsupported, "EGL_MESA_platform_surfaceless is not offered"});
  }
  EGLDisplay display =
      eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  auto described = initialise(display, "surfaceless");
  if (!described) return Unexpected(described.error());
  return std::shared_ptr<EglPlatform>(
      std::make_shared<DisplayPlatform>("surfaceless", display, *described));
}

Expected<std::shared_ptr<EglPlatform>> make_device(const EglContextOptions&) {
  const char* client = client_extensions();
  if (!extension_listed(client, "EGL_EXT_platform_device") ||
      !extension_listed(client, "EGL_EXT_device_enumeration")) {
    return Unexpected(
        Error{RenderErrc::kUnsupported,
              "EGL_EXT_platform_device / EGL_EXT_device_enumeration are not offered"});
  }
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (query_devices == nullptr || query_device_string == nullptr) {
    return Unexpected(Error{RenderErrc::kUnsupported, "eglQueryDevicesEXT is missing"});
  }
  EGLint count = 0;
  if (query_devices(0, nullptr, &count) != EGL_TRUE || count <= 0) {
    return Unexpected(Error{RenderErrc::kNoDevice, "eglQueryDevicesEXT lists no device"});
  }
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
  query_devices(count, devices.data(), &count);
  devices.resize(static_cast<size_t>(std::max(count, 0)));

  struct Candidate {
    EGLDeviceEXT device;
    bool software;
    std::string label;
  };
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < devices.size(); ++i) {
    const char* ext = query_device_string(devices[i], EGL_EXTENSIONS);
    const bool software = extension_listed(ext, "EGL_MESA_device_software");
    std::string label = "device " + std::to_string(i);
    if (extension_listed(ext, "EGL_EXT_device_drm")) {
      if (const char* file = query_device_string(devices[i], EGL_DRM_DEVICE_FILE_EXT)) {
        label += std::string(" ") + file;
      }
    }
    if (software) label += " (software)";
    candidates.push_back({devices[i], software, label});
  }
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return !a.software && b.software; });
  std::string errors;
  for (const Candidate& c : candidates) {
    EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, c.device, nullptr);
    auto described = initialise(display, c.label);
    if (described) {
      return std::shared_ptr<EglPlatform>(
          std::make_shared<DisplayPlatform>("device", display, *described));
    }
    errors += (errors.empty() ? "" : "; ") + described.error().message;
  }
  return Unexpected(Error{RenderErrc::kNoDevice, errors});
}

std::string first_render_node() {
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/dri", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("renderD", 0) == 0) nodes.push_back(entry.path().string());
  }
  std::sort(nodes.begin(), nodes.end());
  return nodes.empty() ? std::string() : nodes.front();
}

Expected<std::shared_ptr<EglPlatform>> make_gbm(const EglContextOptions& options) {
  if (!extension_listed(client_extensions(), "EGL_KHR_platform_gbm") &&
      !extension_listed(client_extensions(), "EGL_MESA_platform_gbm")) {
    return Unexpected(Error{RenderErrc::kUnsupported, "EGL_KHR_platform_gbm is not offered"});
  }
  const std::string node = options.drm_device.empty() ? first_render_node() : options.drm_device;
  if (node.empty())
    return Unexpected(Error{RenderErrc::kNoDevice, "no DRM render node in /dev/dri"});
  const int fd = ::open(node.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return Unexpected(Error{RenderErrc::kNoDevice, "cannot open " + node});
  gbm_device* gbm = gbm_create_device(fd);
  if (gbm == nullptr) {
    ::close(fd);
    return Unexpected(Error{RenderErrc::kNoDevice, "gbm_create_device failed on " + node});
  }
  EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_GBM_KHR, gbm, nullptr);
  auto described = initialise(display, "gbm " + node);
  if (!described) {
    gbm_device_destroy(gbm);
    ::close(fd);
    return Unexpected(described.error());
  }
  return std::shared_ptr<EglPlatform>(
      std::make_shared<DisplayPlatform>("gbm", display, *described, gbm, fd));
}

struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, EglPlatformFactory>> factories;  // in "auto" order
  // Platforms in use, so that two contexts on one EGLDisplay share it (eglTerminate is not
  // reference counted).
  std::map<std::string, std::weak_ptr<EglPlatform>> live;
};

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry;
    reg->factories = {
        {"surfaceless", make_surfaceless}, {"device", make_device}, {"gbm", make_gbm}};
    return reg;
  }();
  return *r;
}

Expected<std::shared_ptr<EglPlatform>> acquire_platform(const std::string& name,
                                                        const EglContextOptions& options) {
  Registry& reg = registry();
  std::lock_guard lock(reg.mutex);
  const std::string key = name + "|" + options.drm_device;
  if (auto it = reg.live.find(key); it != reg.live.end()) {
    if (auto platform = it->second.lock()) return platform;
  }
  auto f = std::find_if(reg.factories.begin(), reg.factories.end(),
                        [&](const auto& entry) { return entry.first == name; });
  if (f == reg.factories.end()) {
    std::string known = "auto";
    for (const auto& entry : reg.factories) known += ", " + entry.first;
    return Unexpected(Error{RenderErrc::kUnknownBackend,
                            "unknown EGL platform '" + name + "' (known: " + known + ")"});
  }
  auto platform = f->second(options);
  if (!platform) return platform;
  if (*platform == nullptr || (*platform)->display() == nullptr) {
    return Unexpected(Error{RenderErrc::kNoDevice, "the '" + name + "' platform gave no display"});
  }
  reg.live[key] = *platform;
  return platform;
}

}  // namespace

bool register_egl_platform(const std::string& name, EglPlatformFactory factory) {
  if (name.empty() || name == "auto" || !factory) return false;
  Registry& reg = registry();
  std::lock_guard lock(reg.mutex);
  for (const auto& entry : reg.factories)
    if (entry.first == name) return false;  // the first stays
  reg.factories.emplace_back(name, std::move(factory));
  return true;
}

std::vector<std::string> egl_platforms() {
  Registry& reg = registry();
  std::lock_guard lock(reg.mutex);
  std::vector<std::string> names;
  for (const auto& entry : reg.factories) names.push_back(entry.first);
  return names;
}

namespace {

// A GLES 3 context on `platform`, current on this thread.
Expected<EGLContext> create_context_on(const EglPlatform& platform,
                                       const EglContextOptions& options) {
  EGLDisplay display = platform.display();
  const char* display_ext = eglQueryString(display, EGL_EXTENSIONS);
  if (!extension_listed(display_ext, "EGL_KHR_surfaceless_context")) {
    return Unexpected(
        Error{RenderErrc::kUnsupported, "EGL_KHR_surfaceless_context is not offered"});
  }
  if (eglBindAPI(EGL_OPENGL_ES_API) != EGL_TRUE) {
    return Unexpected(
        Error{RenderErrc::kContext, "eglBindAPI(GLES) failed (" + last_egl_error() + ")"});
  }
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!extension_listed(display_ext, "EGL_KHR_no_config_context") &&
      !extension_listed(display_ext, "EGL_MESA_configless_context")) {
    // EGL_SURFACE_TYPE 0: any config, with or without a window or pbuffer surface.
    const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE, 0,
                             EGL_NONE};
    EGLint found = 0;
    if (eglChooseConfig(display, wanted, &config, 1, &found) != EGL_TRUE || found < 1) {
      return Unexpected(Error{RenderErrc::kContext, "no EGL config renders GLES 3"});
    }
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION,
                               std::max(options.gles_minor_version, 0), EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) {
    return Unexpected(Error{RenderErrc::kContext, "eglCreateContext(GLES 3." +
                                                      std::to_string(options.gles_minor_version) +
                                                      ") failed (" + last_egl_error() + ")"});
  }
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
    const std::string why = last_egl_error();
    eglDestroyContext(display, context);
    return Unexpected(
        Error{RenderErrc::kContext, "eglMakeCurrent without a surface failed (" + why + ")"});
  }
  return context;
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

Expected<std::unique_ptr<EglContext>> EglContext::create(const EglContextOptions& options) {
  std::string requested = options.platform.empty() ? "auto" : options.platform;
  if (requested == "auto") {
    if (const char* forced = std::getenv("CS_EGL_PLATFORM"); forced && *forced) requested = forced;
  }
  if (client_extensions() == nullptr) {
    return Unexpected(
        Error{RenderErrc::kNoDevice,
              "EGL is unavailable: no EGL driver answers (is Mesa's libegl-mesa0 installed?)"});
  }
  const std::vector<std::string> order =
      requested == "auto" ? egl_platforms() : std::vector<std::string>{requested};

  std::string errors;
  RenderErrc code = RenderErrc::kNoDevice;  // one platform asked for: its own failure's code
  for (const std::string& name : order) {
    auto platform = acquire_platform(name, options);
    if (!platform) {
      errors += (errors.empty() ? "" : "; ") + name + ": " + platform.error().message;
      if (order.size() == 1) code = platform.error().code;
      continue;
    }
    auto context = create_context_on(**platform, options);
    if (!context) {
      errors += (errors.empty() ? "" : "; ") + name + ": " + context.error().message;
      if (order.size() == 1) code = context.error().code;
      continue;
    }
    std::unique_ptr<EglContext> result(new EglContext);
    result->platform_ = std::move(*platform);
    result->context_ = *context;
    result->renderer_ = gl_string(GL_RENDERER);
    result->version_ = gl_string(GL_VERSION);
    glGetIntegerv(GL_MAJOR_VERSION, &result->major_);
    glGetIntegerv(GL_MINOR_VERSION, &result->minor_);
    GLint count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i) {
      const GLubyte* ext = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
      if (ext) result->extensions_.emplace_back(reinterpret_cast<const char*>(ext));
    }
    std::sort(result->extensions_.begin(), result->extensions_.end());
    GlCapabilities& caps = result->capabilities_;
    caps.color_buffer_float = result->has_gl_extension("GL_EXT_color_buffer_float");
    caps.color_buffer_half_float =
        caps.color_buffer_float || result->has_gl_extension("GL_EXT_color_buffer_half_float");
    caps.float_blend = result->has_gl_extension("GL_EXT_float_blend");
    glGetIntegerv(GL_MAX_SAMPLES, &caps.max_samples);
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &caps.max_texture_size);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &caps.max_renderbuffer_size);
    if (result->major_ < 3) {
      return Unexpected(Error{RenderErrc::kContext,
                              name + ": the context is GLES " + std::to_string(result->major_) +
                                  "." + std::to_string(result->minor_) + ", not 3.x"});
    }
    return result;
  }
  return Unexpected(Error{code, "no GLES 3 context: " + errors});
}

EglContext::~EglContext() {
  if (context_ == nullptr || platform_ == nullptr) return;
  EGLDisplay display = platform_->display();
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display, context_);
}

Status EglContext::make_current() const {
  if (eglMakeCurrent(platform_->display(), EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    return Unexpected(
        Error{RenderErrc::kContext, "eglMakeCurrent failed (" + last_egl_error() + ")"});
  }
  return {};
}

bool EglContext::is_current() const { return eglGetCurrentContext() == context_; }

std::string_view EglContext::platform_name() const { return platform_->name(); }

std::string EglContext::platform_description() const { return platform_->description(); }

bool EglContext::has_gl_extension(std::string_view name) const {
  return std::binary_search(extensions_.begin(), extensions_.end(), name);
}

}  // namespace cs::render
