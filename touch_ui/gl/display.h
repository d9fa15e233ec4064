// Where the touch UI's frames go, behind one interface with backends registered by name:
//   "offscreen"  surfaceless EGL (render/egl_context.h, llvmpipe here) into a multisampled FBO;
//                read_frame() gives the last frame as a cv::Mat (tests, golden screenshots).
//   "kms"        DRM/KMS on options.drm_device (default /dev/dri/card0): the connected
//                connector's preferred mode, two GBM scan-out buffers imported into GLES as
//                dma-bufs, drmModePageFlip and a wait for the flip event (vblank) per frame.
//   "window"     development: an X11 window of options' size on $DISPLAY (EGL_PLATFORM_X11_KHR,
//                window surface, eglSwapBuffers per frame); read_frame() reads the back buffer,
//                so call it before end_frame. Its mouse is the "window" input (touch_input.h).
// A Display owns its GL context; every call is made on the thread that created it (the UI's
// render thread). Errors are messages, never exceptions.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "render/egl_context.h"
#include "render/expected.h"

namespace cs::touch_ui {

struct DisplayOptions {
  int width = 1920, height = 1080;  // offscreen size; kms uses the mode's own size
  int samples = 4;                  // MSAA of the frame (0 = none)
  std::string egl_platform = "auto";
  std::string drm_device = "/dev/dri/card0";  // kms
};

class Display {
 public:
  virtual ~Display() = default;
  virtual std::string_view name() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The display's refresh rate (frames per second the render loop aims at).
  virtual double refresh_hz() const { return 60.0; }
  // True where the frame's row 0 is the top of the screen in memory (scan-out), so the painter
  // mirrors y; false for the offscreen FBO (read_frame flips it back).
  virtual bool flip_y() const { return false; }
  // Binds the frame's framebuffer (with a depth buffer) and sets the viewport to all of it.
  virtual render::Status begin_frame() = 0;
  // Shows the frame: resolve (offscreen), or page flip and wait for it (kms).
  virtual render::Status end_frame() = 0;
  // The last finished frame, BGRA, row 0 at the top; an error where the backend cannot read back.
  virtual render::Expected<cv::Mat> read_frame() {
    return cs::Unexpected(render::Error{render::RenderErrc::kUnsupported,
                                        std::string(name()) + " display cannot read frames back"});
  }
  virtual const render::EglContext& context() const = 0;
};

using DisplayFactory =
    std::function<render::Expected<std::unique_ptr<Display>>(const DisplayOptions&)>;
// Adds a backend; false for an empty name or factory, or a name already there (the first stays).
bool register_display_backend(const std::string& name, DisplayFactory factory);
std::vector<std::string> display_backends();
// Creates the named backend; unknown names list the known ones in the error.
render::Expected<std::unique_ptr<Display>> create_display(const std::string& name,
                                                          const DisplayOptions& options = {});

// The built-in "kms" factory (display_kms.cpp).
render::Expected<std::unique_ptr<Display>> create_kms_display(const DisplayOptions& options);
// The built-in "window" factory (display_x11.cpp).
render::Expected<std::unique_ptr<Display>> create_window_display(const DisplayOptions& options);

}  // namespace cs::touch_ui
