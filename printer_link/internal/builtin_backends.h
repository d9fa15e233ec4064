// Factories of the backends built into the registry (private to printer_link).
#pragma once

#include <memory>
#include <string>

#include "printer_link/usb_backend.h"

namespace cs::printer {
std::unique_ptr<UsbBackend> make_libusb_backend(const std::string& options);
}  // namespace cs::printer
