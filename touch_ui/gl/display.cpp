#include "touch_ui/gl/display.h"

#include "touch_ui/gl/internal/backend_registry.h"

#include <algorithm>
#include <mutex>
#include <optional>
#include <utility>

#include "render/gl_resources.h"

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

namespace {

class OffscreenDisplay final : public Display {
 public:
  static render::Expected<std::unique_ptr<Display>> create(const DisplayOptions& options) {
    if (options.width <= 0 || options.height <= 0) {
      return Unexpected(Error{RenderErrc::kInvalidArgument,
                              "offscreen display: bad size " + std::to_string(options.width) +
                                  " x " + std::to_string(options.height)});
    }
    auto context = render::EglContext::create({options.egl_platform, "", 0});
    if (!context)
      return Unexpected(
          Error{context.error().code, "offscreen display: " + context.error().message});
    const int samples =
        options.samples > 1 ? std::min(options.samples, (*context)->capabilities().max_samples) : 0;
    auto fb = render::Framebuffer::create(
        (*context)->capabilities(),
        {options.width, options.height, render::ColorFormat::kRGBA8, true, samples});
    if (!fb) return Unexpected(Error{fb.error().code, "offscreen display: " + fb.error().message});
    std::unique_ptr<OffscreenDisplay> d(new OffscreenDisplay);
    d->context_ = std::move(*context);
    d->framebuffer_.emplace(std::move(*fb));
    return std::unique_ptr<Display>(std::move(d));
  }
  ~OffscreenDisplay() override {
    // The framebuffer's names belong to the context: delete them while it is current.
    if (context_ && context_->make_current()) {
      framebuffer_.reset();
    } else if (framebuffer_) {
      framebuffer_->abandon();
    }
  }
  std::string_view name() const override { return "offscreen"; }
  int width() const override { return framebuffer_->spec().width; }
  int height() const override { return framebuffer_->spec().height; }
  render::Status begin_frame() override {
    framebuffer_->bind();
    return {};
  }
  render::Status end_frame() override {
    // Wait for the frame like a swap would: frame times and latencies are then real.
    glFinish();
    return render::check_gl_errors("offscreen frame");
  }
  render::Expected<cv::Mat> read_frame() override { return framebuffer_->read_color(); }
  const render::EglContext& context() const override { return *context_; }

 private:
  OffscreenDisplay() = default;
  std::unique_ptr<render::EglContext> context_;
  std::optional<render::Framebuffer> framebuffer_;
};

BackendRegistry<DisplayFactory>& registry() {
  static BackendRegistry<DisplayFactory> r({{"offscreen", OffscreenDisplay::create},
                                            {"kms", create_kms_display},
                                            {"window", create_window_display}});
  return r;
}

}  // namespace

bool register_display_backend(const std::string& name, DisplayFactory factory) {
  return registry().add(name, std::move(factory));
}

std::vector<std::string> display_backends() { return registry().names(); }

render::Expected<std::unique_ptr<Display>> create_display(const std::string& name,
                                                          const DisplayOptions& options) {
  std::string known;
  const DisplayFactory factory = registry().find(name, known);
  if (!factory) {
    return Unexpected(Error{RenderErrc::kUnknownBackend,
                            "unknown display backend '" + name + "' (known: " + known + ")"});
  }
  return factory(options);
}

}  // namespace cs::touch_ui
