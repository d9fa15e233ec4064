// "file" backend: the PNG/JPEG files of a folder, in name order, played as a camera. The
// viewfinder shows them downscaled at the configured rate (looping); a still is the full-size
// file of the frame the viewfinder shows (the first before any streaming).
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <condition_variable>
#include <filesystem>
#include <thread>

#include "firmware_host/camera/camera_source.h"

namespace cs::camera {

namespace {

namespace fs = std::filesystem;

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

cv::Mat decode(const fs::path& p) {
  try {
    std::error_code ec;
    if (fs::file_size(p, ec) == 0 || ec) return {};
    return cv::imread(p.string(), cv::IMREAD_COLOR);
  } catch (const std::exception&) {
    return {};
  }
}

class FileCamera final : public CameraSourceBase {
 public:
  explicit FileCamera(CameraConfig config) : CameraSourceBase(std::move(config)) {}
  ~FileCamera() override { close(); }
  std::string_view backend() const override { return "file"; }

 protected:
  Expected<void> do_open() override {
    std::error_code ec;
    const fs::path dir = config_.device;
    if (config_.device.empty() || !fs::is_directory(dir, ec))
      return Unexpected(
          Error{CameraErrc::kNoDevice, "no frame folder at '" + config_.device + "'"});
    frames_.clear();
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file(ec) && is_image(e.path())) frames_.push_back(e.path());
    std::sort(frames_.begin(), frames_.end());
    if (frames_.empty())
      return Unexpected(
          Error{CameraErrc::kNoDevice, "no PNG or JPEG frames in '" + config_.device + "'"});
    current_ = 0;
    sequence_ = 0;
    return {};
  }

  Expected<void> do_start(FrameCallback on_frame) override {
    stop_ = false;
    worker_ = std::thread([this, cb = std::move(on_frame)] { run(cb); });
    return {};
  }

  void do_stop() override {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  Expected<Frame> do_still(bool) override {
    fs::path p;
    {
      std::lock_guard lock(mutex_);
      p = frames_[current_];
    }
    cv::Mat img = decode(p);
    if (img.empty()) return Unexpected(Error{CameraErrc::kDecode, "cannot decode " + p.string()});
    return Frame{img, ++sequence_, std::chrono::steady_clock::now()};
  }

  void do_close() override { frames_.clear(); }

 private:
  void run(const FrameCallback& cb) {
    const auto period = std::chrono::duration<double>(1.0 / std::max(0.1, config_.viewfinder_fps));
    auto next = std::chrono::steady_clock::now();
    size_t index = 0;
    while (true) {
      {
        std::unique_lock lock(mutex_);
        if (wake_.wait_until(lock, next, [this] { return stop_; })) return;
        current_ = index;
      }
      const cv::Mat img = decode(frames_[index]);
      if (!img.empty())  // a damaged file is skipped, the stream goes on
        cb(Frame{fit_inside(img, config_.viewfinder_size), ++sequence_,
                 std::chrono::steady_clock::now()});
      ++index;
      if (index == frames_.size()) {
        if (!config_.loop) return;
        index = 0;
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    }
  }

  std::vector<fs::path> frames_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  size_t current_ = 0;
  std::atomic<std::uint64_t> sequence_{0};
  std::thread worker_;
};

}  // namespace

std::unique_ptr<CameraSource> make_file_camera(const CameraConfig& config) {
  return std::make_unique<FileCamera>(config);
}

}  // namespace cs::camera
