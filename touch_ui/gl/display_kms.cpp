// The "kms" display: DRM/KMS scan-out with GBM buffers rendered by GLES through dma-buf
// EGLImages, so the GL context is render/egl_context's surfaceless one on the "gbm" platform
// (no second EGL setup). Not testable without a display: on this machine it must fail cleanly.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <drm_fourcc.h>
#include <fcntl.h>
#include <gbm.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "render/gl_resources.h"
#include "touch_ui/gl/display.h"

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

namespace {

class KmsDisplay final : public Display {
 public:
  ~KmsDisplay() override {
    if (context_ && context_->make_current()) {
      for (Buffer& b : buffers_) {
        b.fbo.reset();
        b.colour.reset();
        if (b.image != EGL_NO_IMAGE_KHR && destroy_image_) destroy_image_(egl_display_, b.image);
      }
      depth_.reset();
      multisampled_.reset();
    }
    for (Buffer& b : buffers_) {
      if (b.fb_id) drmModeRmFB(fd_, b.fb_id);
      if (b.dmabuf_fd >= 0) ::close(b.dmabuf_fd);
      if (b.bo) gbm_bo_destroy(b.bo);
    }
    if (saved_crtc_) {
      drmModeSetCrtc(fd_, saved_crtc_->crtc_id, saved_crtc_->buffer_id, saved_crtc_->x,
                     saved_crtc_->y, &connector_id_, 1, &saved_crtc_->mode);
      drmModeFreeCrtc(saved_crtc_);
    }
    context_.reset();
    if (gbm_) gbm_device_destroy(gbm_);
    if (fd_ >= 0) ::close(fd_);
  }

  static render::Expected<std::unique_ptr<Display>> create(const DisplayOptions& options) {
    std::unique_ptr<KmsDisplay> d(new KmsDisplay);
    const std::string& node = options.drm_device;
    d->fd_ = ::open(node.c_str(), O_RDWR | O_CLOEXEC);
    if (d->fd_ < 0) {
      return Unexpected(Error{RenderErrc::kNoDevice,
                              "kms display: cannot open " + node + ": " + std::strerror(errno)});
    }
    drmModeRes* res = drmModeGetResources(d->fd_);
    if (res == nullptr)
      return Unexpected(
          Error{RenderErrc::kNoDevice, "kms display: " + node + " is not a KMS device"});
    drmModeConnector* connector = nullptr;
    for (int i = 0; i < res->count_connectors && connector == nullptr; ++i) {
      drmModeConnector* c = drmModeGetConnector(d->fd_, res->connectors[i]);
      if (c && c->connection == DRM_MODE_CONNECTED && c->count_modes > 0) {
        connector = c;
      } else if (c) {
        drmModeFreeConnector(c);
      }
    }
    if (connector == nullptr) {
      drmModeFreeResources(res);
      return Unexpected(Error{RenderErrc::kNoDevice,
                              "kms display: no connected connector with a mode on " + node});
    }
    d->mode_ = connector->modes[0];
    for (int i = 0; i < connector->count_modes; ++i) {
      if (connector->modes[i].type & DRM_MODE_TYPE_PREFERRED) {
        d->mode_ = connector->modes[i];
        break;
      }
    }
    d->connector_id_ = connector->connector_id;
    // The CRTC: the connector's current encoder's, else the first one an encoder can drive.
    uint32_t crtc_id = 0;
    if (drmModeEncoder* e = drmModeGetEncoder(d->fd_, connector->encoder_id)) {
      crtc_id = e->crtc_id;
      drmModeFreeEncoder(e);
    }
    for (int i = 0; i < connector->count_encoders && crtc_id == 0; ++i) {
      drmModeEncoder* e = drmModeGetEncoder(d->fd_, connector->encoders[i]);
      if (!e) continue;
      for (int k = 0; k < res->count_crtcs; ++k) {
        if (e->possible_crtcs & (1u << k)) {
          crtc_id = res->crtcs[k];
          break;
        }
      }
      drmModeFreeEncoder(e);
    }
    drmModeFreeConnector(connector);
    drmModeFreeResources(res);
    if (crtc_id == 0)
      return Unexpected(Error{RenderErrc::kNoDevice, "kms display: no CRTC for the connector"});
    d->crtc_id_ = crtc_id;
    d->saved_crtc_ = drmModeGetCrtc(d->fd_, crtc_id);

    d->gbm_ = gbm_create_device(d->fd_);
    if (!d->gbm_)
      return Unexpected(
          Error{RenderErrc::kNoDevice, "kms display: gbm_create_device failed on " + node});
    const int w = d->mode_.hdisplay, h = d->mode_.vdisplay;
    for (Buffer& b : d->buffers_) {
      b.bo = gbm_bo_create(d->gbm_, static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                           GBM_FORMAT_XRGB8888, GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
      if (!b.bo)
        return Unexpected(Error{RenderErrc::kResource, "kms display: gbm_bo_create failed"});
      const uint32_t handles[4] = {gbm_bo_get_handle(b.bo).u32, 0, 0, 0};
      const uint32_t strides[4] = {gbm_bo_get_stride(b.bo), 0, 0, 0};
      const uint32_t offsets[4] = {0, 0, 0, 0};
      if (drmModeAddFB2(d->fd_, static_cast<uint32_t>(w), static_cast<uint32_t>(h),
                        DRM_FORMAT_XRGB8888, handles, strides, offsets, &b.fb_id, 0) != 0) {
        return Unexpected(
            Error{RenderErrc::kResource,
                  std::string("kms display: drmModeAddFB2 failed: ") + std::strerror(errno)});
      }
      b.dmabuf_fd = gbm_bo_get_fd(b.bo);
      if (b.dmabuf_fd < 0)
        return Unexpected(Error{RenderErrc::kResource, "kms display: gbm_bo_get_fd failed"});
    }
    auto context = render::EglContext::create({"gbm", node, 0});
    if (!context)
      return Unexpected(Error{context.error().code, "kms display: " + context.error().message});
    d->context_ = std::move(*context);
    d->egl_display_ = eglGetCurrentDisplay();
    auto create_image =
        reinterpret_cast<PFNEGLCREATEIMAGEKHRPROC>(eglGetProcAddress("eglCreateImageKHR"));
    d->destroy_image_ =
        reinterpret_cast<PFNEGLDESTROYIMAGEKHRPROC>(eglGetProcAddress("eglDestroyImageKHR"));
    // OES_EGL_image's entry point (gl2ext.h does not mix with gl3.h).
    using ImageTargetStorage = void (*)(GLenum, void*);
    auto target_storage = reinterpret_cast<ImageTargetStorage>(
        eglGetProcAddress("glEGLImageTargetRenderbufferStorageOES"));
    if (!create_image || !d->destroy_image_ || !target_storage) {
      return Unexpected(Error{RenderErrc::kUnsupported,
                              "kms display: EGL_EXT_image_dma_buf_import / OES_EGL_image missing"});
    }
    for (Buffer& b : d->buffers_) {
      const EGLint attributes[] = {EGL_WIDTH,
                                   w,
                                   EGL_HEIGHT,
                                   h,
                                   EGL_LINUX_DRM_FOURCC_EXT,
                                   DRM_FORMAT_XRGB8888,
                                   EGL_DMA_BUF_PLANE0_FD_EXT,
                                   b.dmabuf_fd,
                                   EGL_DMA_BUF_PLANE0_OFFSET_EXT,
                                   0,
                                   EGL_DMA_BUF_PLANE0_PITCH_EXT,
                                   static_cast<EGLint>(gbm_bo_get_stride(b.bo)),
                                   EGL_NONE};
      b.image =
          create_image(d->egl_display_, EGL_NO_CONTEXT, EGL_LINUX_DMA_BUF_EXT, nullptr, attributes);
      if (b.image == EGL_NO_IMAGE_KHR) {
        return Unexpected(
            Error{RenderErrc::kResource, "kms display: eglCreateImageKHR(dma-buf) failed"});
      }
      GLuint rb = 0;
      glGenRenderbuffers(1, &rb);
      b.colour = render::GlRenderbuffer(rb);
      glBindRenderbuffer(GL_RENDERBUFFER, rb);
      target_storage(GL_RENDERBUFFER, b.image);
      GLuint fbo = 0;
      glGenFramebuffers(1, &fbo);
      b.fbo = render::GlFramebuffer(fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        return Unexpected(
            Error{RenderErrc::kResource, "kms display: the scan-out framebuffer is incomplete"});
      }
    }
    const int samples = options.samples > 1
                            ? std::min(options.samples, d->context_->capabilities().max_samples)
                            : 0;
    auto ms = render::Framebuffer::create(d->context_->capabilities(),
                                          {w, h, render::ColorFormat::kRGBA8, true, samples});
    if (!ms) return Unexpected(Error{ms.error().code, "kms display: " + ms.error().message});
    d->multisampled_.emplace(std::move(*ms));
    d->refresh_ = d->mode_.vrefresh > 0 ? d->mode_.vrefresh : 60.0;
    return std::unique_ptr<Display>(std::move(d));
  }

  std::string_view name() const override { return "kms"; }
  int width() const override { return mode_.hdisplay; }
  int height() const override { return mode_.vdisplay; }
  double refresh_hz() const override { return refresh_; }
  bool flip_y() const override { return true; }
  const render::EglContext& context() const override { return *context_; }

  render::Status begin_frame() override {
    multisampled_->bind();
    return {};
  }

  render::Status end_frame() override {
    Buffer& back = buffers_[back_];
    glBindFramebuffer(GL_READ_FRAMEBUFFER, multisampled_->id());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, back.fbo.get());
    glBlitFramebuffer(0, 0, width(), height(), 0, 0, width(), height(), GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glFinish();
    if (!mode_set_) {
      if (drmModeSetCrtc(fd_, crtc_id_, back.fb_id, 0, 0, &connector_id_, 1, &mode_) != 0) {
        return Unexpected(
            Error{RenderErrc::kPresent,
                  std::string("kms display: drmModeSetCrtc failed: ") + std::strerror(errno)});
      }
      mode_set_ = true;
    } else {
      flip_pending_ = true;
      if (drmModePageFlip(fd_, crtc_id_, back.fb_id, DRM_MODE_PAGE_FLIP_EVENT, this) != 0) {
        return Unexpected(
            Error{RenderErrc::kPresent,
                  std::string("kms display: drmModePageFlip failed: ") + std::strerror(errno)});
      }
      drmEventContext events{};
      events.version = 2;
      events.page_flip_handler = [](int, unsigned, unsigned, unsigned, void* data) {
        static_cast<KmsDisplay*>(data)->flip_pending_ = false;
      };
      while (flip_pending_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 1000) <= 0)
          return Unexpected(Error{RenderErrc::kPresent, "kms display: no vblank in 1 s"});
        drmHandleEvent(fd_, &events);
      }
    }
    back_ = 1 - back_;
    return render::check_gl_errors("kms frame");
  }

 private:
  KmsDisplay() = default;
  struct Buffer {
    gbm_bo* bo = nullptr;
    uint32_t fb_id = 0;
    int dmabuf_fd = -1;
    EGLImageKHR image = EGL_NO_IMAGE_KHR;
    render::GlRenderbuffer colour;
    render::GlFramebuffer fbo;
  };
  int fd_ = -1;
  gbm_device* gbm_ = nullptr;
  drmModeModeInfo mode_{};
  uint32_t connector_id_ = 0, crtc_id_ = 0;
  drmModeCrtc* saved_crtc_ = nullptr;
  Buffer buffers_[2];
  int back_ = 0;
  bool mode_set_ = false, flip_pending_ = false;
  double refresh_ = 60.0;
  std::unique_ptr<render::EglContext> context_;
  EGLDisplay egl_display_ = EGL_NO_DISPLAY;
  PFNEGLDESTROYIMAGEKHRPROC destroy_image_ = nullptr;
  std::optional<render::Framebuffer> multisampled_;
  render::GlRenderbuffer depth_;
};

}  // namespace

render::Expected<std::unique_ptr<Display>> create_kms_display(const DisplayOptions& options) {
  return KmsDisplay::create(options);
}

}  // namespace cs::touch_ui
