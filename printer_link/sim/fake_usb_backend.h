// In-process fake IPP-over-USB printer for tests and --simulate (cs_printer_sim; registered as
// "fake" by register_simulated_backends()). It speaks the same protocol as the real device: the
// bytes written to its bulk OUT endpoint go to an IPP printer over TCP (ippeveprinter on
// loopback) and that printer's replies come back on bulk IN. Faults (unplug, stall, timeout,
// garbage descriptors) are injected at exact byte offsets.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "printer_link/usb_backend.h"

namespace cs::printer {

// A valid configuration descriptor with one IPP-USB interface (bulk 0x81 IN, 0x02 OUT).
std::vector<uint8_t> ipp_usb_config_descriptor(uint16_t max_packet = 512);

class FakePrinter {
 public:
  static constexpr std::size_t kNever = std::numeric_limits<std::size_t>::max();

  FakePrinter(std::string peer_host, int peer_port);

  // Test controls; byte offsets count all bytes ever written to bulk OUT.
  void set_descriptors(std::vector<uint8_t> raw);
  void unplug();  // also drops the TCP connection, like pulling the cable
  void plug();    // comes back with a new bus address
  void unplug_at_out_byte(std::size_t offset);
  void stall_at_out_byte(std::size_t offset);    // once; cleared by clear_halt
  void timeout_at_out_byte(std::size_t offset);  // once; partial transfer then timeout
  void stall_next_read();                        // once
  // Makes every bulk OUT transfer take this long (a slow link), so tests can catch a send.
  void set_write_delay(std::chrono::milliseconds delay);

  bool plugged() const;
  std::size_t bytes_out() const { return bytes_out_; }
  std::size_t bytes_in() const { return bytes_in_; }
  int halts_cleared() const { return halts_cleared_; }

 private:
  friend class FakeUsbBackend;
  friend class FakeUsbDevice;
  UsbDeviceId id_locked() const;

  mutable std::mutex mutex_;
  std::string peer_host_;
  int peer_port_;
  std::vector<uint8_t> descriptors_;
  bool plugged_ = true;
  uint8_t address_ = 4;
  bool claimed_ = false;
  bool halted_out_ = false, halted_in_ = false;
  bool stall_next_read_ = false;
  std::chrono::milliseconds write_delay_{0};
  std::size_t unplug_at_ = kNever, stall_at_ = kNever, timeout_at_ = kNever;
  std::atomic<std::size_t> bytes_out_{0}, bytes_in_{0};
  std::atomic<int> halts_cleared_{0};
  std::deque<std::pair<HotplugEvent, UsbDeviceId>> events_;
  int generation_ = 0;  // bumped on every unplug: open handles from before stay dead
};

class FakeUsbBackend final : public UsbBackend {
 public:
  void add_printer(std::shared_ptr<FakePrinter> printer);
  std::vector<UsbDeviceId> enumerate() override;
  std::vector<std::string> rejected() const override;
  cs::Expected<std::unique_ptr<UsbDevice>, UsbStatus> open(const UsbDeviceId& id) override;
  bool set_hotplug_callback(HotplugCallback callback) override;
  void handle_events(std::chrono::milliseconds timeout) override;

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<FakePrinter>> printers_;
  mutable std::vector<std::string> rejected_;
  HotplugCallback callback_;
};

}  // namespace cs::printer
