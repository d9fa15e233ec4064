#include "printer_link/sim/simulated_backends.h"

#include <chrono>
#include <cstdlib>

#include "printer_link/sim/fake_usb_backend.h"

namespace cs::printer {

std::unique_ptr<UsbBackend> make_fake_backend(const std::string& options) {
  std::string peer = options;
  int delay_ms = 0;
  if (const auto comma = peer.find(','); comma != std::string::npos) {
    const std::string opt = peer.substr(comma + 1);
    if (opt.rfind("delay_ms=", 0) == 0) delay_ms = std::atoi(opt.c_str() + 9);
    peer.resize(comma);
  }
  auto backend = std::make_unique<FakeUsbBackend>();
  const auto colon = peer.rfind(':');
  if (colon == std::string::npos) return backend;
  auto fake =
      std::make_shared<FakePrinter>(peer.substr(0, colon), std::atoi(peer.c_str() + colon + 1));
  fake->set_write_delay(std::chrono::milliseconds(delay_ms));
  backend->add_printer(fake);
  return backend;
}

void register_simulated_backends() { register_usb_backend("fake", make_fake_backend); }

}  // namespace cs::printer
