// "v4l2" backend: a UVC webcam through V4L2 memory-mapped streaming (VIDIOC_QUERYCAP, S_FMT,
// REQBUFS, QUERYBUF + mmap, QBUF/DQBUF, STREAMON/STREAMOFF), MJPEG preferred, YUYV accepted,
// decoded with OpenCV. The still switches to the largest frame size with auto exposure and auto
// white balance turned off, so it keeps what the viewfinder settled on.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <thread>

#include "firmware_host/camera/camera_source.h"

namespace cs::camera {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ::ioctl(fd, request, arg);
  while (r == -1 && errno == EINTR);
  return r;
}

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

class V4l2Camera final : public CameraSourceBase {
 public:
  explicit V4l2Camera(CameraConfig config) : CameraSourceBase(std::move(config)) {}
  ~V4l2Camera() override { close(); }
  std::string_view backend() const override { return "v4l2"; }

 protected:
  Expected<void> do_open() override {
    const std::string dev = config_.device.empty() ? "/dev/video0" : config_.device;
    fd_ = ::open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      if (e == ENOENT || e == ENODEV || e == ENXIO)
        return Unexpected(Error{CameraErrc::kNoDevice, "no camera at " + dev});
      if (e == EBUSY) return Unexpected(Error{CameraErrc::kBusy, dev + " is in use"});
      return Unexpected(Error{CameraErrc::kOpenFailed, dev + ": " + std::strerror(e)});
    }
    v4l2_capability cap{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) {
      const std::string why = errno_text("VIDIOC_QUERYCAP");
      close_fd();
      return Unexpected(
          Error{CameraErrc::kUnsupported, dev + " is not a V4L2 device (" + why + ")"});
    }
    const std::uint32_t caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
      close_fd();
      return Unexpected(Error{CameraErrc::kUnsupported, dev + " cannot stream video capture"});
    }
    return {};
  }

  Expected<void> do_start(FrameCallback on_frame) override {
    callback_ = std::move(on_frame);
    if (Expected<void> configured = configure(config_.viewfinder_size); !configured)
      return configured;
    if (Expected<void> streaming = stream_on(); !streaming) return streaming;
    stop_ = false;
    worker_ = std::thread([this] { run(); });
    return {};
  }

  void do_stop() override {
    stop_ = true;
    if (worker_.joinable()) worker_.join();
    stream_off();
  }

  Expected<Frame> do_still(bool streaming) override {
    if (streaming) do_stop();
    set_auto(false);
    Frame still;
    Expected<void> s =
        configure(config_.still_size.area() > 0 ? config_.still_size : largest_size());
    if (s) s = stream_on();
    if (s) {
      // The first frames after a mode switch are often dark or partial: skip two.
      for (int i = 0; i < 3 && s; ++i) s = grab(still, config_.still_timeout);
      stream_off();
    }
    set_auto(true);
    if (streaming) {
      const Expected<void> again = do_start(callback_);
      if (!again && s) mark_failed();
    }
    if (!s) return Unexpected(s.error());
    return still;
  }

  void do_close() override { close_fd(); }

 private:
  struct Buffer {
    void* start = MAP_FAILED;
    size_t length = 0;
  };

  void close_fd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  void set_auto(bool on) {
    // Not every camera has these controls; a missing one is not an error.
    v4l2_control c{};
    c.id = V4L2_CID_EXPOSURE_AUTO;
    c.value = on ? V4L2_EXPOSURE_APERTURE_PRIORITY : V4L2_EXPOSURE_MANUAL;
    xioctl(fd_, VIDIOC_S_CTRL, &c);
    c.id = V4L2_CID_AUTO_WHITE_BALANCE;
    c.value = on ? 1 : 0;
    xioctl(fd_, VIDIOC_S_CTRL, &c);
  }

  cv::Size largest_size() {
    cv::Size best(0, 0);
    v4l2_frmsizeenum fs{};
    fs.pixel_format = format_ ? format_ : V4L2_PIX_FMT_MJPEG;
    for (fs.index = 0; xioctl(fd_, VIDIOC_ENUM_FRAMESIZES, &fs) == 0; ++fs.index) {
      if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        const cv::Size s(static_cast<int>(fs.discrete.width), static_cast<int>(fs.discrete.height));
        if (s.area() > best.area()) best = s;
      } else {
        best = cv::Size(static_cast<int>(fs.stepwise.max_width),
                        static_cast<int>(fs.stepwise.max_height));
        break;
      }
    }
    return best.area() > 0 ? best : cv::Size(1920, 1080);
  }

  Expected<void> configure(cv::Size size) {
    for (std::uint32_t fourcc : {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV}) {
      v4l2_format fmt{};
      fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      fmt.fmt.pix.width = static_cast<std::uint32_t>(size.width);
      fmt.fmt.pix.height = static_cast<std::uint32_t>(size.height);
      fmt.fmt.pix.pixelformat = fourcc;
      fmt.fmt.pix.field = V4L2_FIELD_NONE;
      if (xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) {
        if (errno == ENODEV)
          return Unexpected(Error{CameraErrc::kDisconnected, "camera unplugged"});
        continue;
      }
      if (fmt.fmt.pix.pixelformat != fourcc) continue;
      format_ = fourcc;
      size_ = cv::Size(static_cast<int>(fmt.fmt.pix.width), static_cast<int>(fmt.fmt.pix.height));
      stride_ = static_cast<int>(fmt.fmt.pix.bytesperline);
      return {};
    }
    return Unexpected(Error{CameraErrc::kUnsupported, "the camera offers neither MJPEG nor YUYV"});
  }

  Expected<void> stream_on() {
    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2)
      return Unexpected(Error{CameraErrc::kIo, errno_text("VIDIOC_REQBUFS")});
    buffers_.assign(req.count, {});
    for (std::uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) {
        stream_off();
        return Unexpected(Error{CameraErrc::kIo, errno_text("VIDIOC_QUERYBUF")});
      }
      buffers_[i].length = b.length;
      buffers_[i].start =
          ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
      if (buffers_[i].start == MAP_FAILED || xioctl(fd_, VIDIOC_QBUF, &b) < 0) {
        stream_off();
        return Unexpected(Error{CameraErrc::kIo, errno_text("mmap/VIDIOC_QBUF")});
      }
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0) {
      stream_off();
      return Unexpected(Error{CameraErrc::kIo, errno_text("VIDIOC_STREAMON")});
    }
    streaming_ = true;
    return {};
  }

  void stream_off() {
    if (fd_ < 0) return;
    if (streaming_) {
      v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      xioctl(fd_, VIDIOC_STREAMOFF, &type);
      streaming_ = false;
    }
    for (auto& b : buffers_)
      if (b.start != MAP_FAILED) ::munmap(b.start, b.length);
    if (!buffers_.empty()) {
      v4l2_requestbuffers req{};
      req.count = 0;
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      xioctl(fd_, VIDIOC_REQBUFS, &req);
    }
    buffers_.clear();
  }

  // Waits for one frame, decodes it and gives the buffer back.
  Expected<void> grab(Frame& out, std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r == 0) return Unexpected(Error{CameraErrc::kTimeout, "no frame from the camera"});
    if (r < 0 || (p.revents & (POLLERR | POLLHUP)))
      return Unexpected(Error{CameraErrc::kDisconnected, "the camera stopped answering"});
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN) return Unexpected(Error{CameraErrc::kTimeout, "no frame ready"});
      return Unexpected(Error{errno == ENODEV ? CameraErrc::kDisconnected : CameraErrc::kIo,
                              errno_text("VIDIOC_DQBUF")});
    }
    cv::Mat img;
    try {
      const auto* data = static_cast<const unsigned char*>(buffers_[b.index].start);
      if (format_ == V4L2_PIX_FMT_MJPEG) {
        img = cv::imdecode(
            cv::Mat(1, static_cast<int>(b.bytesused), CV_8U, const_cast<unsigned char*>(data)),
            cv::IMREAD_COLOR);
      } else if (b.bytesused >= static_cast<std::uint32_t>(stride_ * size_.height)) {
        const cv::Mat yuyv(size_, CV_8UC2, const_cast<unsigned char*>(data),
                           static_cast<size_t>(stride_));
        cv::cvtColor(yuyv, img, cv::COLOR_YUV2BGR_YUYV);
      }
    } catch (const std::exception&) {
      img.release();
    }
    xioctl(fd_, VIDIOC_QBUF, &b);
    if (img.empty()) return Unexpected(Error{CameraErrc::kDecode, "a frame could not be decoded"});
    out = Frame{img, ++sequence_, std::chrono::steady_clock::now()};
    return {};
  }

  void run() {
    while (!stop_) {
      Frame f;
      const Expected<void> grabbed = grab(f, std::chrono::milliseconds(200));
      if (!grabbed && grabbed.error().code == CameraErrc::kDisconnected) {
        mark_failed();
        return;
      }
      if (grabbed) {
        f.image = fit_inside(f.image, config_.viewfinder_size);
        callback_(f);
      }
    }
  }

  int fd_ = -1;
  std::uint32_t format_ = 0;
  cv::Size size_;
  int stride_ = 0;
  bool streaming_ = false;
  std::vector<Buffer> buffers_;
  FrameCallback callback_;
  std::atomic<bool> stop_{false};
  std::uint64_t sequence_ = 0;
  std::thread worker_;
};

}  // namespace

std::unique_ptr<CameraSource> make_v4l2_camera(const CameraConfig& config) {
  return std::make_unique<V4l2Camera>(config);
}

}  // namespace cs::camera
