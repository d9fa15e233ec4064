// USB transport for IPP-over-USB printers (USB printer class 7, subclass 1, protocol 4) and
// USB serial (CDC-ACM) filament printers.
//
// A UsbBackend finds printer-class interfaces, and CDC-ACM control + data interface pairs, and
// opens them; a UsbDevice is one claimed interface (CDC-ACM: the claimed pair) with its bulk
// IN/OUT endpoint pair. Backends are registered by name ("libusb"; the simulation library
// cs_printer_sim adds "fake"). Errors are returned as UsbStatus values, never thrown.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/expected.h"

namespace cs::printer {

enum class UsbStatus {
  kOk,
  kTimeout,    // the transfer did not complete in time; `transferred` says how much did
  kStall,      // endpoint halted (LIBUSB_ERROR_PIPE): clear_halt() before retrying
  kNoDevice,   // unplugged: close the device and rediscover it
  kAccess,     // no permission on the device node
  kBusy,       // another driver or process holds the interface
  kNotFound,   // the device is not (or no longer) present
  kInvalid,    // descriptors or arguments are not acceptable
  kIo,         // any other I/O failure
  kCancelled,  // cancel_pending() ended the transfer (libusb LIBUSB_TRANSFER_CANCELLED)
};
const char* to_string(UsbStatus status);

struct UsbTransfer {
  UsbStatus status = UsbStatus::kOk;
  std::size_t transferred = 0;  // bytes actually moved, also after a timeout
};

// ---- Descriptors: parsed into plain structs, then validated before anything trusts them.
struct EndpointDescriptor {
  uint8_t address = 0;     // bEndpointAddress, bit 7 = IN
  uint8_t attributes = 0;  // bmAttributes, bits 0-1 = transfer type (2 = bulk)
  uint16_t max_packet = 0;
};
struct InterfaceDescriptor {
  uint8_t number = 0;
  uint8_t alt_setting = 0;
  uint8_t interface_class = 0, interface_subclass = 0, interface_protocol = 0;
  uint8_t declared_endpoints = 0;  // bNumEndpoints as the device claims it
  std::vector<EndpointDescriptor> endpoints;
};
struct ConfigDescriptor {
  uint8_t value = 0;  // bConfigurationValue
  uint8_t declared_interfaces = 0;
  std::vector<InterfaceDescriptor> interfaces;  // every alternate setting, in order
};

// Parses a raw configuration descriptor (as read from the device or sysfs): checks every
// bLength/bDescriptorType, wTotalLength and that nothing runs past the buffer.
// The error on garbage is the reason, with the offset where it was found.
cs::Expected<ConfigDescriptor, std::string> parse_config_descriptor(std::span<const uint8_t> raw);

// One usable IPP-over-USB interface: class 7/1/4 with exactly one bulk IN and one bulk OUT.
struct IppUsbInterface {
  uint8_t config_value = 0;
  uint8_t number = 0;
  uint8_t alt_setting = 0;
  uint8_t bulk_in = 0;   // endpoint address (0x8N)
  uint8_t bulk_out = 0;  // endpoint address (0x0N)
  uint16_t max_packet_in = 0, max_packet_out = 0;
};

// Semantic checks on a parsed configuration; returns the IPP-USB interfaces that pass and
// one reason per printer-class 7/1/4 interface that was rejected.
std::vector<IppUsbInterface> find_ipp_usb_interfaces(const ConfigDescriptor& config,
                                                     std::vector<std::string>* rejected);

// What the interface of a UsbDeviceId is: an IPP-USB printer interface, or the data interface
// of a CDC-ACM serial port (a Marlin board), whose control interface takes the class requests.
enum class UsbInterfaceKind { kIppUsb, kCdcAcm };
const char* to_string(UsbInterfaceKind kind);

struct UsbDeviceId {
  uint8_t bus = 0, address = 0;
  uint16_t vendor = 0, product = 0;
  std::string serial;
  IppUsbInterface interface;  // kCdcAcm: the data interface (bulk IN/OUT)
  UsbInterfaceKind kind = UsbInterfaceKind::kIppUsb;
  uint8_t control_interface = 0;  // kCdcAcm: the communications interface, claimed too
  std::string describe() const;   // "bus 1 addr 4 (04f9:2042) if 0", "... if 0+1 (cdc-acm)"
  bool same_device(const UsbDeviceId& other) const {
    return bus == other.bus && address == other.address;
  }
};

// One claimed IPP-USB interface. Thread-safety: one thread may write while another reads.
class UsbDevice {
 public:
  virtual ~UsbDevice() = default;
  virtual const UsbDeviceId& id() const = 0;
  // Host-to-device control request on endpoint 0 (CDC-ACM SET_LINE_CODING and the like).
  // Devices that cannot issue one answer kInvalid.
  virtual UsbStatus control_out(uint8_t /*request_type*/, uint8_t /*request*/, uint16_t /*value*/,
                                uint16_t /*index*/, std::span<const uint8_t> /*data*/,
                                std::chrono::milliseconds /*timeout*/) {
    return UsbStatus::kInvalid;
  }
  virtual UsbTransfer bulk_write(std::span<const uint8_t> data,
                                 std::chrono::milliseconds timeout) = 0;
  virtual UsbTransfer bulk_read(std::span<uint8_t> buffer, std::chrono::milliseconds timeout) = 0;
  // Cancels what is pending on the endpoint and clears its halt condition.
  virtual UsbStatus clear_halt(uint8_t endpoint) = 0;
  // From any thread: ends every transfer in flight on this device, which then returns
  // kCancelled with the bytes that did move (libusb_cancel_transfer). Transfers started
  // afterwards are not affected. The default, for devices with nothing asynchronous to
  // cancel, does nothing.
  virtual void cancel_pending() {}
};

enum class HotplugEvent { kArrived, kLeft };
using HotplugCallback = std::function<void(HotplugEvent, const UsbDeviceId&)>;

class UsbBackend {
 public:
  virtual ~UsbBackend() = default;
  // IPP-USB interfaces, and CDC-ACM pairs, whose descriptors passed validation, one entry per
  // device (the first usable IPP-USB interface, else the first CDC-ACM pair).
  virtual std::vector<UsbDeviceId> enumerate() = 0;
  // Devices that looked like printers but were refused, with the reason.
  virtual std::vector<std::string> rejected() const = 0;
  // Opens the device and claims the interface (CDC-ACM: both), detaching a kernel driver
  // (usblp, cdc_acm) if needed. The device is never null; the error is why it did not open.
  virtual cs::Expected<std::unique_ptr<UsbDevice>, UsbStatus> open(const UsbDeviceId& id) = 0;
  // Registers the callback; returns false if the backend cannot hotplug (then poll enumerate).
  virtual bool set_hotplug_callback(HotplugCallback callback) = 0;
  // Dispatches pending hotplug events; waits at most `timeout`.
  virtual void handle_events(std::chrono::milliseconds timeout) = 0;
};

// Registry of backends by name. "libusb" is built in; `options` is backend specific. The
// simulated "fake" comes from register_simulated_backends() (printer_link/sim).
using UsbBackendFactory = std::function<std::unique_ptr<UsbBackend>(const std::string& options)>;
// A name is registered once: a second registration of it returns false and the first stays.
bool register_usb_backend(const std::string& name, UsbBackendFactory factory);
// The backend, never null; the error "no USB backend NAME" when no backend has that name or
// its factory made none (libusb could not start).
cs::Expected<std::unique_ptr<UsbBackend>, std::string> create_usb_backend(
    const std::string& name, const std::string& options = {});
std::vector<std::string> usb_backend_names();

// Writes all of `data`, in transfers of at most `timeout` each, until `deadline` passes.
// A timeout with a partial transfer continues after the bytes that did go out; a stall is
// cleared (at most `max_stalls` times) and the rest is retried. Returns the total written.
UsbTransfer write_all(UsbDevice& device, std::span<const uint8_t> data,
                      std::chrono::milliseconds timeout, std::chrono::milliseconds deadline,
                      int max_stalls = 3);

}  // namespace cs::printer
