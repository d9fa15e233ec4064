// The simulated USB backends of cs_printer_sim, for --simulate, the demo and the tests. The core
// registry (usb_backend.h) knows only "libusb"; a program that offers the simulation registers
// these by name once at start.
#pragma once

#include <memory>
#include <string>

#include "printer_link/usb_backend.h"

namespace cs::printer {

// The fake USB backend with one FakePrinter bridged to the IPP peer at `options`
// ("HOST:PORT[,delay_ms=N]", the delay per transfer: a slow link; printer.fake_options);
// without a colon in `options`, a backend with no printer.
std::unique_ptr<UsbBackend> make_fake_backend(const std::string& options);

// Registers make_fake_backend as "fake" with register_usb_backend. Calling it again does nothing.
void register_simulated_backends();

}  // namespace cs::printer
