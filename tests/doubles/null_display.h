// A display nobody looks at: frames are drawn on a surfaceless EGL context into a small
// framebuffer and dropped, as fast as the render loop asks. For tests of the touch UI's logic
// where no picture is compared; it counts what it was given.
#pragma once

#include <GLES3/gl3.h>

#include <atomic>
#include <memory>
#include <optional>

#include "render/egl_context.h"
#include "render/gl_resources.h"
#include "touch_ui/gl/display.h"

namespace cs::testing {

class NullDisplay final : public touch_ui::Display {
 public:
  // Frames begun and ended on every NullDisplay of the process.
  static std::atomic<int>& frames_shown() {
    static std::atomic<int> frames{0};
    return frames;
  }

  static render::Expected<std::unique_ptr<touch_ui::Display>> create(
      const touch_ui::DisplayOptions& options) {
    auto context = render::EglContext::create({options.egl_platform, "", 0});
    if (!context) return cs::Unexpected(context.error());
    auto fb = render::Framebuffer::create(
        (*context)->capabilities(),
        {options.width, options.height, render::ColorFormat::kRGBA8, true, 0});
    if (!fb) return cs::Unexpected(fb.error());
    std::unique_ptr<NullDisplay> d(new NullDisplay);
    d->context_ = std::move(*context);
    d->framebuffer_.emplace(std::move(*fb));
    return std::unique_ptr<touch_ui::Display>(std::move(d));
  }
  ~NullDisplay() override {
    if (context_ && context_->make_current()) {
      framebuffer_.reset();
    } else if (framebuffer_) {
      framebuffer_->abandon();
    }
  }

  std::string_view name() const override { return "null"; }
  int width() const override { return framebuffer_->spec().width; }
  int height() const override { return framebuffer_->spec().height; }
  double refresh_hz() const override { return 1000.0; }
  render::Status begin_frame() override {
    framebuffer_->bind();
    return {};
  }
  render::Status end_frame() override {
    ++frames_shown();
    return {};
  }
  const render::EglContext& context() const override { return *context_; }

 private:
  NullDisplay() = default;
  std::unique_ptr<render::EglContext> context_;
  std::optional<render::Framebuffer> framebuffer_;
};

}  // namespace cs::testing
