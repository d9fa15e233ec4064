#include "firmware_host/kiosk_deps.h"

#include <string>

#include "printer_link/filament_driver.h"
#include "printer_link/sim/simulated_backends.h"

namespace cs::kiosk {

KioskDeps make_kiosk_deps(const KioskConfig& config) {
  KioskDeps deps;
  deps.printer_driver = [config]() -> PrinterService::DriverFactory::result_type {
    std::shared_ptr<printer::UsbBackend> usb;
    if (config.printer_backend == "fake") {
      usb = printer::make_fake_backend(config.printer_fake_options);
    } else {
      auto created = printer::create_usb_backend(config.printer_backend);
      if (!created) return cs::Unexpected(created.error());
      usb = std::move(created).value();
    }
    if (config.printer_driver == "marlin") {  // G-code over USB serial (CDC-ACM)
      printer::FilamentDriverOptions options;
      options.usb_id = config.printer_usb_id;
      return printer::make_filament_driver(usb, options);
    }
    // IPP over USB
    auto port = std::make_shared<printer::UsbPrinterPort>(usb, config.state_dir + "/run",
                                                          config.printer_usb_id);
    return printer::make_ipp_driver(port);
  };
  deps.camera = [backend = config.camera_backend](const camera::CameraConfig& cc) {
    return camera::create_camera(backend, cc);
  };
  return deps;
}

}  // namespace cs::kiosk
