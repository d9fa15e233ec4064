// USB CDC-ACM (virtual serial port) printers: Marlin boards enumerate as a communications
// interface (class 0x02, subclass 0x02 ACM) paired with a data interface (class 0x0A) whose
// bulk IN/OUT endpoints carry the serial stream. This finds that pair in a configuration
// descriptor and sets the port up with the PSTN class requests (SET_LINE_CODING,
// SET_CONTROL_LINE_STATE).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "printer_link/usb_backend.h"

namespace cs::printer {

struct CdcAcmInterface {
  uint8_t config_value = 0;
  uint8_t control_interface = 0;  // class 0x02 / subclass 0x02: takes the class requests
  uint8_t data_interface = 0;     // class 0x0A: bulk IN + bulk OUT
  uint8_t bulk_in = 0, bulk_out = 0;
  uint8_t notify_in = 0;  // interrupt IN on the control interface, 0 if none
  uint16_t max_packet_in = 0, max_packet_out = 0;
  // The data interface as the bulk pair UsbDevice uses (UsbDeviceId::interface).
  IppUsbInterface bulk_pair() const;
};

// Control interfaces pair with the data interface numbered right after them (the layout of
// every Marlin board's USB stack); a lone control + data pair also pairs. One reason per
// refused interface goes to `rejected`.
std::vector<CdcAcmInterface> find_cdc_acm_interfaces(const ConfigDescriptor& config,
                                                     std::vector<std::string>* rejected);

// The device id of a CDC-ACM port (kind kCdcAcm, data interface as the bulk pair, control
// interface number), and back: the port a device id names (the control interface is the
// one before the data interface when the id is not a CDC-ACM one, as on the fake).
void set_cdc_acm_port(const CdcAcmInterface& port, UsbDeviceId* id);
CdcAcmInterface cdc_acm_port_of(const UsbDeviceId& id);

// CDC PSTN 1.2, 6.3.10/6.3.11: the 7-byte line coding (little-endian dwDTERate, bCharFormat,
// bParityType, bDataBits).
struct LineCoding {
  uint32_t baud = 115200;
  uint8_t stop_bits = 0;  // 0 = 1 stop bit, 1 = 1.5, 2 = 2
  uint8_t parity = 0;     // 0 none, 1 odd, 2 even, 3 mark, 4 space
  uint8_t data_bits = 8;
};
std::array<uint8_t, 7> encode_line_coding(const LineCoding& coding);

constexpr uint8_t kCdcRequestType = 0x21;  // host-to-device, class, interface
constexpr uint8_t kCdcSetLineCoding = 0x20;
constexpr uint8_t kCdcSetControlLineState = 0x22;

// Sends SET_LINE_CODING, then SET_CONTROL_LINE_STATE with DTR and RTS (most Marlin boards
// reboot on the DTR edge, so the host then waits for the firmware before streaming). The error
// is the status of the request that failed (kInvalid: the device has no class requests).
cs::Expected<void, UsbStatus> configure_cdc_acm(
    UsbDevice& device, const CdcAcmInterface& port, const LineCoding& coding,
    std::chrono::milliseconds timeout = std::chrono::milliseconds(1000));

// A valid configuration descriptor of a CDC-ACM serial port (control interface 0 with
// interrupt IN 0x83, data interface 1 with bulk 0x81 IN / 0x02 OUT), for tests and the fake.
std::vector<uint8_t> cdc_acm_config_descriptor(uint16_t max_packet = 64);

}  // namespace cs::printer
