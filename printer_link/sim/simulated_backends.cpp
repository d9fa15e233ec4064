#include "printer_link/sim/simulated_backends.h"

#include <cstdlib>

#include "printer_link/sim/fake_usb_backend.h"

namespace cs::printer {

std::unique_ptr<UsbBackend> make_fake_backend(const std::string& options) {
  // options: "HOST:PORT" of the IPP printer the fake device bridges to.
  auto backend = std::make_unique<FakeUsbBackend>();
  const auto colon = options.rfind(':');
  if (colon != std::string::npos) {
    const int port = std::atoi(options.c_str() + colon + 1);
    if (port > 0)
      backend->add_printer(std::make_shared<FakePrinter>(options.substr(0, colon), port));
  }
  return backend;
}

void register_simulated_backends() { register_usb_backend("fake", make_fake_backend); }

}  // namespace cs::printer
