// "libcamera" backend (libcamera 0.0.3, pinned in CMake): one CameraManager per process, shared
// by every camera source and started once; cameraAdded/cameraRemoved are watched (a removed
// camera moves its source to kFailed). The viewfinder runs with auto exposure and auto white
// balance; the still is taken with AeEnable = false and AwbEnable = false and the exposure
// time, analogue gain and colour gains the viewfinder last reported, so the still looks like
// the preview the child saw.
#include <sys/mman.h>

#include <libcamera/libcamera.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <map>
#include <optional>

#include "firmware_host/camera/camera_source.h"

namespace cs::camera {

namespace {

namespace lc = libcamera;

// The process's single CameraManager, alive while any source uses it.
Expected<std::shared_ptr<lc::CameraManager>> shared_manager() {
  static std::mutex mutex;
  static std::weak_ptr<lc::CameraManager> weak;
  std::lock_guard lock(mutex);
  if (auto existing = weak.lock()) return existing;
  auto* raw = new lc::CameraManager();
  const int r = raw->start();
  if (r < 0) {
    delete raw;
    return Unexpected(Error{CameraErrc::kOpenFailed, std::string("libcamera ") +
                                                         lc::CameraManager::version() +
                                                         " could not start: " + std::strerror(-r)});
  }
  std::shared_ptr<lc::CameraManager> manager(raw, [](lc::CameraManager* m) {
    m->stop();
    delete m;
  });
  weak = manager;
  return manager;
}

struct Mapping {
  void* base = MAP_FAILED;
  size_t length = 0;
  const unsigned char* data = nullptr;  // start of the plane
};

class LibcameraCamera final : public CameraSourceBase {
 public:
  explicit LibcameraCamera(CameraConfig config) : CameraSourceBase(std::move(config)) {}
  ~LibcameraCamera() override { close(); }
  std::string_view backend() const override { return "libcamera"; }

 protected:
  Expected<void> do_open() override {
    Expected<std::shared_ptr<lc::CameraManager>> manager = shared_manager();
    if (!manager) return Unexpected(manager.error());
    manager_ = std::move(*manager);
    const auto cameras = manager_->cameras();
    if (cameras.empty()) {
      manager_.reset();
      return Unexpected(Error{CameraErrc::kNoDevice, std::string("no camera found by libcamera ") +
                                                         lc::CameraManager::version()});
    }
    camera_ = config_.device.empty() ? cameras.front() : manager_->get(config_.device);
    if (!camera_) {
      manager_.reset();
      return Unexpected(
          Error{CameraErrc::kNoDevice, "no libcamera camera '" + config_.device + "'"});
    }
    if (camera_->acquire() < 0) {
      camera_.reset();
      manager_.reset();
      return Unexpected(Error{CameraErrc::kBusy, "the camera is in use by another process"});
    }
    manager_->cameraRemoved.connect(this, &LibcameraCamera::on_removed);
    manager_->cameraAdded.connect(this, &LibcameraCamera::on_added);
    camera_->requestCompleted.connect(this, &LibcameraCamera::on_request);
    return {};
  }

  Expected<void> do_start(FrameCallback on_frame) override {
    callback_ = std::move(on_frame);
    still_mode_ = false;
    lc::ControlList controls(lc::controls::controls);
    controls.set(lc::controls::AeEnable, true);
    controls.set(lc::controls::AwbEnable, true);
    return start_stream(lc::StreamRole::Viewfinder, config_.viewfinder_size, controls);
  }

  void do_stop() override { stop_stream(); }

  Expected<Frame> do_still(bool streaming) override {
    if (streaming) stop_stream();
    lc::ControlList controls(lc::controls::controls);
    controls.set(lc::controls::AeEnable, false);
    controls.set(lc::controls::AwbEnable, false);
    {
      std::lock_guard lock(meta_mutex_);
      if (exposure_us_) controls.set(lc::controls::ExposureTime, *exposure_us_);
      if (gain_) controls.set(lc::controls::AnalogueGain, *gain_);
      if (colour_gains_)
        controls.set(lc::controls::ColourGains, lc::Span<const float, 2>(colour_gains_->data(), 2));
    }
    {
      std::lock_guard lock(still_mutex_);
      still_.reset();
    }
    still_mode_ = true;
    const Expected<void> started =
        start_stream(lc::StreamRole::StillCapture, config_.still_size, controls);
    Expected<Frame> still = started ? wait_for_still() : Unexpected(started.error());
    stop_stream();
    still_mode_ = false;
    if (streaming && !do_start(callback_)) mark_failed();
    return still;
  }

  void do_close() override {
    stop_stream();
    if (camera_) {
      camera_->requestCompleted.disconnect(this);
      camera_->release();
      camera_.reset();
    }
    if (manager_) {
      manager_->cameraRemoved.disconnect(this);
      manager_->cameraAdded.disconnect(this);
      manager_.reset();
    }
  }

 private:
  void on_removed(std::shared_ptr<lc::Camera> cam) {
    if (cam && camera_ && cam->id() == camera_->id()) mark_failed();
  }
  void on_added(std::shared_ptr<lc::Camera>) { ++cameras_added_; }

  // The first frame of the still stream, or kTimeout after config_.still_timeout.
  Expected<Frame> wait_for_still() {
    std::unique_lock lock(still_mutex_);
    if (!still_cv_.wait_for(lock, config_.still_timeout, [this] { return still_.has_value(); }))
      return Unexpected(Error{CameraErrc::kTimeout, "the camera sent no still"});
    return *still_;
  }

  Expected<void> start_stream(lc::StreamRole role, cv::Size size, const lc::ControlList& controls) {
    config_lc_ = camera_->generateConfiguration({role});
    if (!config_lc_ || config_lc_->empty())
      return Unexpected(
          Error{CameraErrc::kUnsupported, "the camera has no configuration for this"});
    lc::StreamConfiguration& sc = config_lc_->at(0);
    if (size.area() > 0)
      sc.size = lc::Size(static_cast<unsigned>(size.width), static_cast<unsigned>(size.height));
    sc.pixelFormat = lc::formats::RGB888;  // bytes B, G, R: OpenCV's order
    if (config_lc_->validate() == lc::CameraConfiguration::Invalid)
      return Unexpected(Error{CameraErrc::kUnsupported, "the camera rejects the configuration"});
    if (camera_->configure(config_lc_.get()) < 0)
      return Unexpected(Error{CameraErrc::kIo, "the camera could not be configured"});
    stream_ = sc.stream();
    format_ = sc.pixelFormat;
    size_ = cv::Size(static_cast<int>(sc.size.width), static_cast<int>(sc.size.height));
    stride_ = static_cast<int>(sc.stride);
    allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
    if (allocator_->allocate(stream_) < 0) {
      allocator_.reset();
      return Unexpected(Error{CameraErrc::kIo, "no frame buffers"});
    }
    for (const auto& buffer : allocator_->buffers(stream_)) {
      std::vector<Mapping> planes;
      for (const auto& plane : buffer->planes()) {
        Mapping m;
        m.length = plane.offset + plane.length;
        m.base = ::mmap(nullptr, m.length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
        if (m.base == MAP_FAILED) {
          stop_stream();
          return Unexpected(Error{CameraErrc::kIo, "frame buffer mmap failed"});
        }
        m.data = static_cast<const unsigned char*>(m.base) + plane.offset;
        planes.push_back(m);
      }
      maps_[buffer.get()] = planes;
      auto request = camera_->createRequest();
      if (!request || request->addBuffer(stream_, buffer.get()) < 0) {
        stop_stream();
        return Unexpected(Error{CameraErrc::kIo, "cannot make a capture request"});
      }
      requests_.push_back(std::move(request));
    }
    if (camera_->start(&controls) < 0) {
      stop_stream();
      return Unexpected(Error{CameraErrc::kIo, "the camera did not start"});
    }
    running_ = true;
    for (auto& request : requests_) camera_->queueRequest(request.get());
    return {};
  }

  void stop_stream() {
    if (running_ && camera_) camera_->stop();
    running_ = false;
    requests_.clear();
    for (auto& [buffer, planes] : maps_)
      for (auto& m : planes)
        if (m.base != MAP_FAILED) ::munmap(m.base, m.length);
    maps_.clear();
    if (allocator_ && stream_) allocator_->free(stream_);
    allocator_.reset();
  }

  cv::Mat convert(const lc::FrameBuffer* buffer) {
    const auto it = maps_.find(buffer);
    if (it == maps_.end() || it->second.empty()) return {};
    auto* data = const_cast<unsigned char*>(it->second[0].data);
    const size_t step = static_cast<size_t>(stride_);
    cv::Mat out;
    try {
      if (format_ == lc::formats::RGB888) {
        out = cv::Mat(size_, CV_8UC3, data, step).clone();
      } else if (format_ == lc::formats::BGR888) {
        cv::cvtColor(cv::Mat(size_, CV_8UC3, data, step), out, cv::COLOR_RGB2BGR);
      } else if (format_ == lc::formats::YUYV) {
        cv::cvtColor(cv::Mat(size_, CV_8UC2, data, step), out, cv::COLOR_YUV2BGR_YUYV);
      } else if (format_ == lc::formats::MJPEG) {
        const unsigned used = buffer->metadata().planes()[0].bytesused;
        out = cv::imdecode(cv::Mat(1, static_cast<int>(used), CV_8U, data), cv::IMREAD_COLOR);
      }
    } catch (const std::exception&) {
      out.release();
    }
    return out;
  }

  // libcamera's thread.
  void on_request(lc::Request* request) {
    if (request->status() == lc::Request::RequestCancelled) return;
    const auto& meta = request->metadata();
    {
      std::lock_guard lock(meta_mutex_);
      if (auto e = meta.get(lc::controls::ExposureTime)) exposure_us_ = *e;
      if (auto g = meta.get(lc::controls::AnalogueGain)) gain_ = *g;
      if (auto c = meta.get(lc::controls::ColourGains))
        colour_gains_ = std::array<float, 2>{(*c)[0], (*c)[1]};
    }
    if (request->buffers().empty()) return;
    cv::Mat img = convert(request->buffers().begin()->second);
    Frame frame{img, ++sequence_, std::chrono::steady_clock::now()};
    if (still_mode_) {
      if (img.empty()) return;
      std::lock_guard lock(still_mutex_);
      if (!still_) still_ = frame;
      still_cv_.notify_all();
      return;
    }
    if (!img.empty() && callback_) {
      frame.image = fit_inside(img, config_.viewfinder_size);
      callback_(frame);
    }
    request->reuse(lc::Request::ReuseBuffers);
    if (running_) camera_->queueRequest(request);
  }

  std::shared_ptr<lc::CameraManager> manager_;
  std::shared_ptr<lc::Camera> camera_;
  std::unique_ptr<lc::CameraConfiguration> config_lc_;
  std::unique_ptr<lc::FrameBufferAllocator> allocator_;
  std::vector<std::unique_ptr<lc::Request>> requests_;
  std::map<const lc::FrameBuffer*, std::vector<Mapping>> maps_;
  lc::Stream* stream_ = nullptr;
  lc::PixelFormat format_;
  cv::Size size_;
  int stride_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<bool> still_mode_{false};
  std::atomic<int> cameras_added_{0};
  FrameCallback callback_;
  std::atomic<std::uint64_t> sequence_{0};
  std::mutex meta_mutex_;
  std::optional<std::int32_t> exposure_us_;
  std::optional<float> gain_;
  std::optional<std::array<float, 2>> colour_gains_;
  std::mutex still_mutex_;
  std::condition_variable still_cv_;
  std::optional<Frame> still_;
};

}  // namespace

std::unique_ptr<CameraSource> make_libcamera_camera(const CameraConfig& config) {
  return std::make_unique<LibcameraCamera>(config);
}

}  // namespace cs::camera
