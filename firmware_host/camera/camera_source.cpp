#include "firmware_host/camera/camera_source.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <map>

namespace cs::camera {

std::string_view errc_name(CameraErrc c) {
  switch (c) {
    case CameraErrc::kNoDevice:
      return "no_device";
    case CameraErrc::kBusy:
      return "busy";
    case CameraErrc::kOpenFailed:
      return "open_failed";
    case CameraErrc::kUnsupported:
      return "unsupported";
    case CameraErrc::kBadState:
      return "bad_state";
    case CameraErrc::kIo:
      return "io";
    case CameraErrc::kTimeout:
      return "timeout";
    case CameraErrc::kDecode:
      return "decode";
    case CameraErrc::kDisconnected:
      return "disconnected";
    case CameraErrc::kUnknownBackend:
      return "unknown_backend";
  }
  return "unknown";
}

std::string_view state_name(CameraState s) {
  switch (s) {
    case CameraState::kClosed:
      return "closed";
    case CameraState::kOpen:
      return "open";
    case CameraState::kStreaming:
      return "streaming";
    case CameraState::kFailed:
      return "failed";
  }
  return "unknown";
}

CameraState CameraSourceBase::state() const {
  std::lock_guard lock(state_mutex_);
  return state_;
}

void CameraSourceBase::set_state(CameraState s) {
  std::lock_guard lock(state_mutex_);
  state_ = s;
}

void CameraSourceBase::mark_failed() {
  std::lock_guard lock(state_mutex_);
  if (state_ == CameraState::kOpen || state_ == CameraState::kStreaming)
    state_ = CameraState::kFailed;
}

namespace {
Unexpected<Error> bad_state(std::string_view call, CameraState s) {
  return Unexpected(Error{
      CameraErrc::kBadState,
      std::string(call) + " is not allowed while the camera is " + std::string(state_name(s))});
}
}  // namespace

Expected<void> CameraSourceBase::open() {
  std::lock_guard call(call_mutex_);
  if (state() != CameraState::kClosed) return bad_state("open", state());
  Expected<void> opened = do_open();
  if (opened) set_state(CameraState::kOpen);
  return opened;
}

Expected<void> CameraSourceBase::start_viewfinder(FrameCallback on_frame) {
  std::lock_guard call(call_mutex_);
  if (state() != CameraState::kOpen) return bad_state("start_viewfinder", state());
  if (!on_frame)
    return Unexpected(Error{CameraErrc::kBadState, "start_viewfinder needs a callback"});
  Expected<void> started = do_start(std::move(on_frame));
  if (started) set_state(CameraState::kStreaming);
  return started;
}

Expected<void> CameraSourceBase::stop_viewfinder() {
  std::lock_guard call(call_mutex_);
  if (state() != CameraState::kStreaming) return bad_state("stop_viewfinder", state());
  do_stop();
  set_state(CameraState::kOpen);
  return {};
}

Expected<Frame> CameraSourceBase::capture_still() {
  std::lock_guard call(call_mutex_);
  const CameraState s = state();
  if (s != CameraState::kOpen && s != CameraState::kStreaming) return bad_state("capture_still", s);
  Expected<Frame> still = do_still(s == CameraState::kStreaming);
  if (still && still->image.empty())
    return Unexpected(Error{CameraErrc::kIo, "the camera returned an empty still"});
  return still;
}

void CameraSourceBase::close() {
  std::lock_guard call(call_mutex_);
  const CameraState s = state();
  if (s == CameraState::kClosed) return;
  if (s == CameraState::kStreaming || s == CameraState::kFailed) do_stop();
  do_close();
  set_state(CameraState::kClosed);
}

cv::Mat fit_inside(const cv::Mat& image, cv::Size box) {
  if (image.empty() || box.width <= 0 || box.height <= 0) return image;
  const double s = std::min({1.0, static_cast<double>(box.width) / image.cols,
                             static_cast<double>(box.height) / image.rows});
  if (s >= 1.0) return image;
  cv::Mat out;
  cv::resize(image, out,
             cv::Size(std::max(1, static_cast<int>(image.cols * s)),
                      std::max(1, static_cast<int>(image.rows * s))),
             0, 0, cv::INTER_AREA);
  return out;
}

namespace {
struct Registry {
  Registry() {
    // Built-ins are registered here rather than by static initialisers, which a static
    // library would drop.
    factories["file"] = make_file_camera;
    factories["v4l2"] = make_v4l2_camera;
    factories["libcamera"] = make_libcamera_camera;
  }
  std::mutex mutex;
  std::map<std::string, BackendFactory> factories;
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

bool register_camera_backend(const std::string& name, BackendFactory factory) {
  if (name.empty() || !factory) return false;
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  return r.factories.emplace(name, std::move(factory)).second;
}

std::vector<std::string> camera_backends() {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

Expected<std::unique_ptr<CameraSource>> create_camera(const std::string& backend,
                                                      const CameraConfig& config) {
  auto& r = registry();
  BackendFactory factory;
  {
    std::lock_guard lock(r.mutex);
    const auto it = r.factories.find(backend);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory)
    return Unexpected(
        Error{CameraErrc::kUnknownBackend, "no camera backend named '" + backend + "'"});
  try {
    auto source = factory(config);
    if (!source) return Unexpected(Error{CameraErrc::kOpenFailed, "backend made no camera"});
    return source;
  } catch (const std::exception& e) {
    return Unexpected(Error{CameraErrc::kOpenFailed, e.what()});
  }
}

}  // namespace cs::camera
