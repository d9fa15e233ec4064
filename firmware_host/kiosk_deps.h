// The hardware the kiosk runs on, injected as factories: the daemon's main builds them from the
// configuration (make_kiosk_deps); tests may hand in their own.
#pragma once

#include <functional>
#include <memory>

#include "firmware_host/camera/camera_source.h"
#include "firmware_host/kiosk_config.h"
#include "firmware_host/printer_service.h"

namespace cs::kiosk {

struct KioskDeps {
  // The printer, made on the printer thread: IPP over USB or G-code over USB serial, through
  // the configured USB backend. An error when there is none (the printer status then says so
  // and sessions still build and queue).
  PrinterService::DriverFactory printer_driver;
  // A camera, not yet open, for the configured device.
  std::function<camera::Expected<std::unique_ptr<camera::CameraSource>>(
      const camera::CameraConfig&)>
      camera;
};

// printer.driver (ipp, marlin) over printer.backend (libusb, or "fake": the simulated printer
// of printer.fake_options "HOST:PORT[,delay_ms=N]"), and camera.backend (file, v4l2,
// libcamera), by name.
KioskDeps make_kiosk_deps(const KioskConfig& config);

}  // namespace cs::kiosk
