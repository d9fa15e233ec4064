#include "firmware_host/kiosk_deps.h"

#include <cstdlib>
#include <string>

#include "printer_link/filament_driver.h"
#include "printer_link/sim/fake_usb_backend.h"

namespace cs::kiosk {
namespace {

// "HOST:PORT[,delay_ms=N]": the fake printer's IPP peer and an optional slow link.
std::shared_ptr<printer::UsbBackend> make_fake_backend(const std::string& options) {
  std::string peer = options;
  int delay_ms = 0;
  if (const auto comma = peer.find(','); comma != std::string::npos) {
    const std::string opt = peer.substr(comma + 1);
    if (opt.rfind("delay_ms=", 0) == 0) delay_ms = std::atoi(opt.c_str() + 9);
    peer.resize(comma);
  }
  const auto colon = peer.rfind(':');
  auto backend = std::make_shared<printer::FakeUsbBackend>();
  if (colon == std::string::npos) return backend;
  auto fake = std::make_shared<printer::FakePrinter>(peer.substr(0, colon),
                                                     std::atoi(peer.c_str() + colon + 1));
  fake->set_write_delay(std::chrono::milliseconds(delay_ms));
  backend->add_printer(fake);
  return backend;
}

}  // namespace

KioskDeps make_kiosk_deps(const KioskConfig& config) {
  KioskDeps deps;
  deps.printer_driver = [config]() -> PrinterService::DriverFactory::result_type {
    std::shared_ptr<printer::UsbBackend> usb;
    if (config.printer_backend == "fake") {
      usb = make_fake_backend(config.printer_fake_options);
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
