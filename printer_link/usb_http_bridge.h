// Bridges the bulk endpoints of an IPP-over-USB interface to a local AF_UNIX stream socket,
// so that libcups (httpConnect2 on the socket path) speaks HTTP to the printer, the way
// ipp-usb bridges to TCP. One client connection at a time; the USB side is one byte stream.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/expected.h"
#include "printer_link/usb_backend.h"

namespace cs::printer {

class UsbHttpBridge {
 public:
  struct Options {
    std::chrono::milliseconds read_timeout{50};       // one bulk IN transfer
    std::chrono::milliseconds write_timeout{500};     // one bulk OUT transfer
    std::chrono::milliseconds write_deadline{20000};  // a whole chunk, across timeouts
    int max_stalls = 3;                               // clear_halt retries per chunk
  };
  struct Stats {
    std::size_t to_device = 0, from_device = 0, dropped = 0;
    int stalls_cleared = 0, connections = 0;
  };

  // Listens on `socket_path` (removed first if it exists). The bridge is never null; the
  // error says why the socket could not be set up.
  static cs::Expected<std::unique_ptr<UsbHttpBridge>, std::string> start(
      std::shared_ptr<UsbDevice> device, const std::string& socket_path, const Options& options);
  ~UsbHttpBridge();
  UsbHttpBridge(const UsbHttpBridge&) = delete;
  UsbHttpBridge& operator=(const UsbHttpBridge&) = delete;

  const std::string& socket_path() const { return path_; }
  // First fatal USB status (kOk while healthy). kNoDevice: close the device and rediscover.
  UsbStatus failure() const { return failure_.load(); }
  Stats stats() const;
  // Bytes of the current (or last) client connection that reached the device: zero means
  // a failed exchange cannot have left anything at the printer.
  std::size_t connection_bytes_to_device() const { return connection_out_.load(); }
  // From any thread: abandons the exchange in progress. The bridge fails with kCancelled
  // (the client sees its connection drop) and the transfers in flight are cancelled.
  void cancel();

 private:
  UsbHttpBridge(std::shared_ptr<UsbDevice> device, std::string path, const Options& options,
                int listen_fd, int wake_fd);
  void serve_clients();     // socket -> bulk OUT
  void pump_from_device();  // bulk IN -> socket
  void fail(UsbStatus status);

  std::shared_ptr<UsbDevice> device_;
  std::string path_;
  Options options_;
  int listen_fd_;
  int wake_fd_;  // eventfd: stop request
  std::atomic<bool> stop_{false};
  std::atomic<UsbStatus> failure_{UsbStatus::kOk};
  std::atomic<std::size_t> connection_out_{0};
  mutable std::mutex client_mutex_;
  int client_fd_ = -1;
  mutable std::mutex stats_mutex_;
  Stats stats_;
  std::thread server_, pump_;
};

}  // namespace cs::printer
