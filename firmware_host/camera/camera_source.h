// The kiosk camera behind one narrow interface, with backends registered by name:
//   "file"      PNG/JPEG frames from a folder played as a camera (tests, demo);
//   "v4l2"      a UVC webcam through V4L2 mmap streaming;
//   "libcamera" a CSI camera through libcamera 0.0.3.
// A low-resolution viewfinder stream feeds the UI through a callback; a still is one
// full-resolution frame, taken with exposure and white balance locked where the backend can.
// Errors are returned as cs::Expected (a value or an Error: code and message); no exception
// leaves this component. See docs/architecture.md, "Errors".
//
// State machine (guarded in CameraSourceBase; anything else is refused with kBadState):
//
//   kClosed --open()--> kOpen --start_viewfinder()--> kStreaming
//      ^                  |  ^                            |
//      |                  |  +------stop_viewfinder()-----+
//      +----close()-------+----------close()--------------+
//   capture_still(): in kOpen or kStreaming, the state is unchanged (the viewfinder pauses).
//   A lost device moves kOpen/kStreaming to kFailed; close() returns to kClosed.
#pragma once

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.h"

namespace cs::camera {

// Success is an Expected with a value; these are the ways a call fails.
enum class CameraErrc {
  kNoDevice,     // no camera (or frame folder) there
  kBusy,         // another process holds it
  kOpenFailed,   // it is there but cannot be opened
  kUnsupported,  // no usable format or capability
  kBadState,     // the call is not allowed in the current state
  kIo,           // streaming failed
  kTimeout,
  kDecode,        // a frame could not be decoded
  kDisconnected,  // the device went away
  kUnknownBackend,
};

std::string_view errc_name(CameraErrc code);

using Error = cs::Error<CameraErrc>;  // .code, .message
template <class T>
using Expected = cs::Expected<T, Error>;

struct Frame {
  cv::Mat image;  // CV_8UC3 BGR
  std::uint64_t sequence = 0;
  std::chrono::steady_clock::time_point time;
};

struct CameraConfig {
  std::string device;                  // folder, /dev/videoN, or libcamera id ("" = first)
  cv::Size viewfinder_size{640, 480};  // frames are fitted inside this
  double viewfinder_fps = 15;
  cv::Size still_size{0, 0};  // 0 x 0: the largest the camera offers
  std::chrono::milliseconds still_timeout{3000};
  bool loop = true;  // file backend: start over after the last frame
};

enum class CameraState { kClosed, kOpen, kStreaming, kFailed };
std::string_view state_name(CameraState state);

using FrameCallback = std::function<void(const Frame&)>;

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual std::string_view backend() const = 0;
  virtual CameraState state() const = 0;
  virtual Expected<void> open() = 0;
  // on_frame runs on the backend's thread; it must return quickly.
  virtual Expected<void> start_viewfinder(FrameCallback on_frame) = 0;
  virtual Expected<void> stop_viewfinder() = 0;
  virtual Expected<Frame> capture_still() = 0;
  virtual void close() = 0;
};

// Implements the state machine; backends fill in the do_* steps, each called with the state
// already checked and never concurrently.
class CameraSourceBase : public CameraSource {
 public:
  explicit CameraSourceBase(CameraConfig config) : config_(std::move(config)) {}
  ~CameraSourceBase() override = default;
  CameraState state() const final;
  Expected<void> open() final;
  Expected<void> start_viewfinder(FrameCallback on_frame) final;
  Expected<void> stop_viewfinder() final;
  Expected<Frame> capture_still() final;
  void close() final;

 protected:
  virtual Expected<void> do_open() = 0;
  virtual Expected<void> do_start(FrameCallback on_frame) = 0;
  virtual void do_stop() = 0;
  virtual Expected<Frame> do_still(bool streaming) = 0;
  virtual void do_close() = 0;
  // From any thread: the device is gone.
  void mark_failed();
  // Backends call close() from their destructor so do_close() runs while they exist.
  const CameraConfig config_;

 private:
  mutable std::mutex state_mutex_;
  std::mutex call_mutex_;  // one public call at a time
  CameraState state_ = CameraState::kClosed;
  void set_state(CameraState s);
};

// Fits `image` inside `box` keeping its aspect (never enlarges).
cv::Mat fit_inside(const cv::Mat& image, cv::Size box);

using BackendFactory = std::function<std::unique_ptr<CameraSource>(const CameraConfig&)>;

// Registry of backends. The three built-in ones are always registered. A name is registered
// once: registering it again (or an empty name, or no factory) is refused with false, and the
// first factory stays.
bool register_camera_backend(const std::string& name, BackendFactory factory);
std::vector<std::string> camera_backends();

// The named backend's camera, not yet open; kUnknownBackend for a name not registered,
// kOpenFailed when the factory makes none or throws.
Expected<std::unique_ptr<CameraSource>> create_camera(const std::string& backend,
                                                      const CameraConfig& config);

// Built-in backend factories (also reachable through create_camera).
std::unique_ptr<CameraSource> make_file_camera(const CameraConfig& config);
std::unique_ptr<CameraSource> make_v4l2_camera(const CameraConfig& config);
std::unique_ptr<CameraSource> make_libcamera_camera(const CameraConfig& config);

}  // namespace cs::camera
