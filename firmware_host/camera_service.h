// The kiosk's camera: opens the configured one (and its calibration), runs the viewfinder on the
// capture screen and turns a still into the session's drawing through the capture pipeline.
// A missing camera is not an error of the kiosk: status() says why, and every open() tries
// again.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "firmware_host/camera/camera_source.h"
#include "firmware_host/kiosk_config.h"
#include "pipeline/capture/camera_calibration.h"
#include "session/session_ui.h"

namespace cs::kiosk {

// The child-facing line while the kiosk has no camera: the session stays on attract.
inline constexpr const char* kCameraRestingMessage = "The camera is resting: please ask staff";

class CameraService {
 public:
  using CameraFactory = std::function<camera::Expected<std::unique_ptr<camera::CameraSource>>(
      const camera::CameraConfig&)>;
  CameraService(const KioskConfig& config, CameraFactory factory);

  // Opens the camera (camera.device) and loads camera.calibration once. Whether it is open.
  bool open();
  void close();
  std::string status() const;  // "camera: ..." for the status line

  // capture: frames go to `ui` from the camera's thread until stop_viewfinder().
  void start_viewfinder(SessionUi& ui);
  void stop_viewfinder();
  // The still -> `dir`/photo.png -> capture pipeline -> `dir`/drawing.png. False with the
  // child's instruction (capture::refusal_message) when the photo cannot be used. `on_progress`
  // runs between the slow steps (the watchdog heartbeat).
  bool take_still(const std::string& dir, std::string* child_message,
                  const std::function<void()>& on_progress);

 private:
  const KioskConfig& config_;
  CameraFactory factory_;
  mutable std::mutex mutex_;
  std::unique_ptr<camera::CameraSource> camera_;
  std::string status_ = "camera: not opened";
  std::optional<capture::CameraCalibration> calibration_;
};

}  // namespace cs::kiosk
