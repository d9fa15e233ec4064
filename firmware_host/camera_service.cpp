#include "firmware_host/camera_service.h"

#include <filesystem>

#include "firmware_host/kiosk_log.h"
#include "pipeline/capture/capture.h"
#include "pipeline/capture/photo_io.h"

namespace cs::kiosk {
namespace fs = std::filesystem;

namespace {
// The capture pipeline on a still, as `creatureshop capture` runs it: calibration, undistort,
// sheet, rectify, white balance. Never throws.
capture::CaptureResult capture_safely(const cv::Mat& still,
                                      const std::optional<capture::CameraCalibration>& calib) {
  capture::CaptureOptions options;
  options.calibration = calib;
  try {
    return capture::capture_drawing(still, options);
  } catch (...) {
    capture::CaptureResult failed;
    failed.internal_error = "capture failed";
    return failed;
  }
}
}  // namespace

CameraService::CameraService(const KioskConfig& config, CameraFactory factory)
    : config_(config), factory_(std::move(factory)) {}

bool CameraService::open() {
  std::lock_guard lock(mutex_);
  if (camera_ && (camera_->state() == camera::CameraState::kOpen ||
                  camera_->state() == camera::CameraState::kStreaming))
    return true;
  if (camera_) camera_->close();  // failed (unplugged): start over
  camera_.reset();
  camera::CameraConfig cc;
  cc.device = config_.camera_device;
  auto created = factory_ ? factory_(cc)
                          : camera::Expected<std::unique_ptr<camera::CameraSource>>(cs::Unexpected(
                                camera::Error{camera::CameraErrc::kNoDevice, "no camera backend"}));
  camera::Expected<void> opened;
  if (created) opened = (*created)->open();
  if (!created || !opened) {
    const camera::Error& e = created ? opened.error() : created.error();
    const std::string why = std::string(camera::errc_name(e.code)) + ": " + e.message;
    if (status_.find(why) == std::string::npos) log_line("camera resting: " + why);
    status_ = "camera: resting (" + why + ")";
    return false;
  }
  camera_ = std::move(*created);
  std::string note;
  std::error_code ec;
  if (!calibration_ && !config_.camera_calibration.empty() &&
      fs::exists(config_.camera_calibration, ec)) {
    if (auto loaded = capture::load_calibration(config_.camera_calibration))
      calibration_ = std::move(*loaded);
    else
      note = ", calibration unreadable (" + loaded.error().message + ")";
  }
  status_ = "camera: " + std::string(camera_->backend()) + " open" +
            (calibration_ ? ", calibrated" : ", not calibrated") + note;
  log_line(status_);
  return true;
}

void CameraService::close() {
  stop_viewfinder();
  std::lock_guard lock(mutex_);
  if (camera_) camera_->close();
}

std::string CameraService::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

void CameraService::start_viewfinder(SessionUi& ui) {
  std::lock_guard lock(mutex_);
  if (!camera_ || camera_->state() != camera::CameraState::kOpen) return;
  const auto started = camera_->start_viewfinder(
      [&ui](const camera::Frame& frame) { ui.show_viewfinder(frame.image); });
  if (!started) log_line("viewfinder: " + started.error().message);
}

void CameraService::stop_viewfinder() {
  std::lock_guard lock(mutex_);
  if (camera_ && camera_->state() == camera::CameraState::kStreaming)
    (void)camera_->stop_viewfinder();  // a camera that cannot stop is closed next
}

bool CameraService::take_still(const std::string& dir, std::string* child_message,
                               const std::function<void()>& on_progress) {
  camera::Expected<camera::Frame> still = cs::Unexpected(camera::Error{});
  {
    std::lock_guard lock(mutex_);
    if (!camera_) {
      *child_message = kCameraRestingMessage;
      return false;
    }
    still = camera_->capture_still();
  }
  on_progress();
  const std::string retry(capture::refusal_message(capture::Refusal::kUnreadable));
  if (!still || still->image.empty()) {
    log_line("camera still failed: " + (still ? std::string() : still.error().message));
    *child_message = retry;
    return false;
  }
  if (auto written = capture::write_png_atomic(dir + "/photo.png", still->image); !written) {
    log_line("cannot write the photo: " + written.error().message);
    *child_message = retry;
    return false;
  }
  const capture::CaptureResult result = capture_safely(still->image, calibration_);
  on_progress();
  if (!result.internal_error.empty()) {
    log_line("capture: " + result.internal_error);
    *child_message = retry;
    return false;
  }
  if (!result.ok()) {
    log_line("capture refused: " + std::string(capture::refusal_name(result.refusal)) + " (" +
             result.detail + ")");
    *child_message = std::string(capture::refusal_message(result.refusal));
    return false;
  }
  if (auto written = capture::write_png_atomic(dir + "/drawing.png", result.drawing); !written) {
    log_line("cannot write the drawing: " + written.error().message);
    *child_message = retry;
    return false;
  }
  std::error_code ec;
  fs::remove(dir + "/photo.png", ec);         // the rectified drawing is all the session keeps
  fs::remove(dir + "/annotations.json", ec);  // marks made on an earlier photo do not fit it
  return true;
}

}  // namespace cs::kiosk
