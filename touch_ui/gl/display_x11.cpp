// The "window" display and input (development): an Xlib window of the configured size, EGL on
// EGL_PLATFORM_X11_KHR with a window surface, eglSwapBuffers per frame; mouse button 1 is touch
// finger 0 and closing the window ends the input. The GLES 3 context is render::EglContext's,
// on an EGL platform this file registers ("x11-window") for the window's EGLDisplay; the window
// surface is bound to it in begin_frame.
#include <GLES3/gl3.h>
#include <poll.h>

#include <atomic>
#include <mutex>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/gl_resources.h"
#include "touch_ui/gl/display.h"
#include "touch_ui/gl/touch_input.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
// Xlib's macros collide with project names (render::Status).
#undef Status

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

namespace {

std::string egl_error() {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(eglGetError()));
  return buf;
}

bool listed(const char* extensions, std::string_view name) {
  if (!extensions) return false;
  std::string_view all(extensions);
  for (size_t at = 0; (at = all.find(name, at)) != std::string_view::npos; at += name.size()) {
    const bool starts = at == 0 || all[at - 1] == ' ';
    const bool ends = at + name.size() == all.size() || all[at + name.size()] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// The window's EGLDisplay as a render::EglPlatform; eglTerminate when the last context goes.
class X11Platform final : public render::EglPlatform {
 public:
  explicit X11Platform(EGLDisplay display) : display_(display) {}
  ~X11Platform() override { eglTerminate(display_); }
  std::string_view name() const override { return "x11-window"; }
  void* display() const override { return display_; }
  std::string description() const override { return "X11 window"; }

 private:
  EGLDisplay display_;
};

// Handed from WindowDisplay::create to the platform factory on the same thread.
thread_local std::shared_ptr<render::EglPlatform> pending_platform;
std::atomic<int> window_serial{0};

class WindowDisplay;
std::mutex open_window_mutex;
WindowDisplay* open_window = nullptr;  // the window the "window" input reads

class WindowDisplay final : public Display {
 public:
  static render::Expected<std::unique_ptr<Display>> create(const DisplayOptions& options) {
    const char* name = std::getenv("DISPLAY");
    if (!name || !*name) {
      return Unexpected(
          Error{RenderErrc::kNoDevice, "window display: no X display ($DISPLAY is not set)"});
    }
    if (options.width <= 0 || options.height <= 0) {
      return Unexpected(Error{RenderErrc::kInvalidArgument,
                              "window display: bad size " + std::to_string(options.width) + " x " +
                                  std::to_string(options.height)});
    }
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!listed(client, "EGL_EXT_platform_x11") && !listed(client, "EGL_KHR_platform_x11")) {
      return Unexpected(
          Error{RenderErrc::kUnsupported, "window display: EGL offers no X11 platform"});
    }
    std::unique_ptr<WindowDisplay> d(new WindowDisplay);
    d->x_ = XOpenDisplay(name);
    if (!d->x_) {
      return Unexpected(Error{RenderErrc::kNoDevice,
                              "window display: cannot open X display '" + std::string(name) + "'"});
    }
    d->egl_ = eglGetPlatformDisplay(EGL_PLATFORM_X11_KHR, d->x_, nullptr);
    if (d->egl_ == EGL_NO_DISPLAY || eglInitialize(d->egl_, nullptr, nullptr) != EGL_TRUE) {
      d->egl_ = EGL_NO_DISPLAY;
      return Unexpected(Error{RenderErrc::kContext,
                              "window display: eglInitialize on X11 failed (" + egl_error() + ")"});
    }
    auto platform = std::make_shared<X11Platform>(d->egl_);
    // A window config with depth, multisampled as asked when the driver has it.
    EGLConfig config = nullptr;
    for (int samples : {options.samples > 1 ? options.samples : 0, 0}) {
      const EGLint wanted[] = {EGL_SURFACE_TYPE,
                               EGL_WINDOW_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_ES3_BIT,
                               EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_SAMPLE_BUFFERS,
                               samples > 0 ? 1 : 0,
                               EGL_SAMPLES,
                               samples,
                               EGL_NONE};
      EGLint found = 0;
      if (eglChooseConfig(d->egl_, wanted, &config, 1, &found) == EGL_TRUE && found > 0) break;
      config = nullptr;
    }
    if (!config)
      return Unexpected(
          Error{RenderErrc::kContext, "window display: no EGL window config for GLES 3"});
    EGLint visual_id = 0;
    eglGetConfigAttrib(d->egl_, config, EGL_NATIVE_VISUAL_ID, &visual_id);
    XVisualInfo wanted_visual{};
    wanted_visual.visualid = static_cast<VisualID>(visual_id);
    int visuals = 0;
    XVisualInfo* visual = XGetVisualInfo(d->x_, VisualIDMask, &wanted_visual, &visuals);
    if (!visual)
      return Unexpected(
          Error{RenderErrc::kContext, "window display: no X visual for the EGL config"});
    const ::Window root = RootWindow(d->x_, visual->screen);
    XSetWindowAttributes attributes{};
    attributes.colormap = XCreateColormap(d->x_, root, visual->visual, AllocNone);
    attributes.event_mask = ButtonPressMask | ButtonReleaseMask | Button1MotionMask;
    d->colormap_ = attributes.colormap;
    d->window_ = XCreateWindow(d->x_, root, 0, 0, static_cast<unsigned>(options.width),
                               static_cast<unsigned>(options.height), 0, visual->depth, InputOutput,
                               visual->visual, CWColormap | CWEventMask, &attributes);
    XFree(visual);
    XStoreName(d->x_, d->window_, "CreatureShop Kiosk");
    XSizeHints hints{};  // fixed size: the layouts are for this many pixels
    hints.flags = PMinSize | PMaxSize;
    hints.min_width = hints.max_width = options.width;
    hints.min_height = hints.max_height = options.height;
    XSetWMNormalHints(d->x_, d->window_, &hints);
    d->delete_atom_ = XInternAtom(d->x_, "WM_DELETE_WINDOW", False);
    XSetWMProtocols(d->x_, d->window_, &d->delete_atom_, 1);
    XMapWindow(d->x_, d->window_);
    XFlush(d->x_);

    ::Window native = d->window_;
    d->surface_ = eglCreatePlatformWindowSurface(d->egl_, config, &native, nullptr);
    if (d->surface_ == EGL_NO_SURFACE) {
      return Unexpected(
          Error{RenderErrc::kContext,
                "window display: eglCreatePlatformWindowSurface failed (" + egl_error() + ")"});
    }
    // The context comes from render::EglContext on this display (a platform per window).
    static std::once_flag registered;
    std::call_once(registered, [] {
      render::register_egl_platform(
          "x11-window",
          [](const render::EglContextOptions&)
              -> render::Expected<std::shared_ptr<render::EglPlatform>> {
            if (!pending_platform) {
              return Unexpected(
                  Error{RenderErrc::kUnsupported, "only the window display opens this platform"});
            }
            return std::move(pending_platform);
          });
    });
    pending_platform = platform;
    // drm_device only keys the platform cache here: one entry per window.
    auto context = render::EglContext::create(
        {"x11-window", "window-" + std::to_string(window_serial.fetch_add(1)), 0});
    pending_platform.reset();
    if (!context)
      return Unexpected(Error{context.error().code, "window display: " + context.error().message});
    d->context_ = std::move(*context);
    d->platform_ = std::move(platform);
    d->context_handle_ = eglGetCurrentContext();
    d->width_ = options.width;
    d->height_ = options.height;
    if (auto bound = d->bind(); !bound) return Unexpected(bound.error());
    std::lock_guard lock(open_window_mutex);
    open_window = d.get();
    return std::unique_ptr<Display>(std::move(d));
  }

  ~WindowDisplay() override {
    {
      std::lock_guard lock(open_window_mutex);
      if (open_window == this) open_window = nullptr;
    }
    if (egl_ != EGL_NO_DISPLAY) {
      eglMakeCurrent(egl_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surface_ != EGL_NO_SURFACE) eglDestroySurface(egl_, surface_);
      context_.reset();
      if (platform_) {
        platform_.reset();  // eglTerminate once the context has gone
      } else {
        eglTerminate(egl_);
      }
    }
    if (x_) {
      if (window_) XDestroyWindow(x_, window_);
      if (colormap_) XFreeColormap(x_, colormap_);
      XCloseDisplay(x_);
    }
  }

  std::string_view name() const override { return "window"; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  render::Status begin_frame() override {
    if (auto bound = bind(); !bound) return bound;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, width_, height_);
    return {};
  }
  render::Status end_frame() override {
    if (eglSwapBuffers(egl_, surface_) != EGL_TRUE) {
      return Unexpected(Error{RenderErrc::kPresent,
                              "window display: eglSwapBuffers failed (" + egl_error() + ")"});
    }
    return render::check_gl_errors("window frame");
  }
  // The frame being drawn (the back buffer): call it before end_frame.
  render::Expected<cv::Mat> read_frame() override {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    cv::Mat rgba(height_, width_, CV_8UC4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    if (auto ok = render::check_gl_errors("window read_frame"); !ok) {
      return Unexpected(ok.error());
    }
    cv::Mat flipped, bgra;
    cv::flip(rgba, flipped, 0);
    cv::cvtColor(flipped, bgra, cv::COLOR_RGBA2BGRA);
    return bgra;
  }
  const render::EglContext& context() const override { return *context_; }

  // Mouse button 1 as finger 0; false once the window was closed.
  bool poll_input(std::vector<InputEvent>& out, std::chrono::milliseconds timeout) {
    if (closed_) return false;
    if (XPending(x_) == 0) {
      pollfd p{ConnectionNumber(x_), POLLIN, 0};
      ::poll(&p, 1, static_cast<int>(timeout.count()));
    }
    const auto now = std::chrono::steady_clock::now();
    while (XPending(x_) > 0) {
      XEvent e;
      XNextEvent(x_, &e);
      if (e.type == ButtonPress && e.xbutton.button == Button1) {
        out.push_back({InputEvent::kDown, 0, float(e.xbutton.x), float(e.xbutton.y), {}, now});
      } else if (e.type == MotionNotify && (e.xmotion.state & Button1Mask)) {
        out.push_back({InputEvent::kMove, 0, float(e.xmotion.x), float(e.xmotion.y), {}, now});
      } else if (e.type == ButtonRelease && e.xbutton.button == Button1) {
        out.push_back({InputEvent::kUp, 0, float(e.xbutton.x), float(e.xbutton.y), {}, now});
      } else if (e.type == ClientMessage &&
                 static_cast<Atom>(e.xclient.data.l[0]) == delete_atom_) {
        closed_ = true;
      }
    }
    return !closed_;
  }

 private:
  WindowDisplay() = default;
  render::Status bind() {
    if (eglGetCurrentSurface(EGL_DRAW) == surface_ && eglGetCurrentContext() == context_handle_) {
      return {};
    }
    if (eglMakeCurrent(egl_, surface_, surface_, context_handle_) != EGL_TRUE) {
      return Unexpected(
          Error{RenderErrc::kContext,
                "window display: eglMakeCurrent with the window failed (" + egl_error() + ")"});
    }
    return {};
  }

  ::Display* x_ = nullptr;
  ::Window window_ = 0;
  Colormap colormap_ = 0;
  Atom delete_atom_ = 0;
  EGLDisplay egl_ = EGL_NO_DISPLAY;
  EGLSurface surface_ = EGL_NO_SURFACE;
  EGLContext context_handle_ = EGL_NO_CONTEXT;
  std::shared_ptr<render::EglPlatform> platform_;
  std::unique_ptr<render::EglContext> context_;
  int width_ = 0, height_ = 0;
  bool closed_ = false;
};

class WindowInput final : public TouchInput {
 public:
  std::string_view name() const override { return "window"; }
  bool poll(std::vector<InputEvent>& out, std::chrono::milliseconds timeout) override {
    std::lock_guard lock(open_window_mutex);
    if (!open_window || !open_window->poll_input(out, timeout)) {
      error_ = "the window was closed";
      return false;
    }
    return true;
  }
  std::string error() const override { return error_; }

 private:
  std::string error_;
};

}  // namespace

render::Expected<std::unique_ptr<Display>> create_window_display(const DisplayOptions& options) {
  return WindowDisplay::create(options);
}

render::Expected<std::unique_ptr<TouchInput>> create_window_input(const TouchInputOptions&) {
  std::lock_guard lock(open_window_mutex);
  if (!open_window) {
    return Unexpected(Error{RenderErrc::kNoDevice,
                            "window input: no window display is open (ui.display = window)"});
  }
  return std::unique_ptr<TouchInput>(std::make_unique<WindowInput>());
}

}  // namespace cs::touch_ui
