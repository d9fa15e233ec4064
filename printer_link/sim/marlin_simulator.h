// A simulated Marlin printer for tests and --simulate (cs_printer_sim): a TCP endpoint on loopback
// that a FakePrinter (fake USB backend) bridges its bulk endpoints to, so the host side runs the
// same UsbDevice code path as on a real CDC-ACM printer. It parses lines like Marlin's serial
// parser (line numbers, XOR checksums, M110), queues them in a command buffer of
// `buffer_size` slots, answers "ok" when a command is taken, and injects faults: resend
// requests at a configurable rate, busy: keep-alives, temperature reports, a dropped link, a
// silent printer and a fatal error, each at an exact line.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace cs::printer {

struct MarlinSimulatorOptions {
  int buffer_size = 4;                                // Marlin BUFSIZE
  double resend_rate = 0;                             // chance that a received line is "corrupt"
  uint32_t seed = 1;                                  // for the resend draws
  std::chrono::microseconds command_time{200};        // time to execute one command
  long busy_every = 0;                                // every n-th command takes long (0 = never)
  std::chrono::milliseconds busy_duration{30};        // how long such a command takes
  std::chrono::milliseconds busy_interval{10};        // "echo:busy: processing" period meanwhile
  std::chrono::milliseconds temperature_interval{0};  // auto-report period (0 = off)
  long drop_link_at_line = -1;    // after taking this line: the link drops (on_drop)
  long silent_from_line = -1;     // after taking this line: never answers again
  long fatal_error_at_line = -1;  // this line halts the printer ("Error:Printer halted")
};

class MarlinSimulator {
 public:
  explicit MarlinSimulator(MarlinSimulatorOptions options = {});
  ~MarlinSimulator();
  MarlinSimulator(const MarlinSimulator&) = delete;
  MarlinSimulator& operator=(const MarlinSimulator&) = delete;

  int port() const { return port_; }  // 127.0.0.1:port, or 0 if it could not listen
  // Called (on the simulator's thread) when the link drops by command: a test unplugs the
  // FakePrinter here, so the host sees NO_DEVICE as with a pulled cable.
  void set_on_drop(std::function<void()> on_drop);

  // What the firmware executed, in order, without line numbers (M110 excluded).
  std::vector<std::string> executed() const;
  long resends_requested() const { return resends_.load(); }
  long checksum_errors_seen() const { return checksum_errors_.load(); }
  long out_of_order_seen() const { return out_of_order_.load(); }
  // Lines that arrived while all buffer slots were taken: a real printer would lose them.
  long overflows() const { return overflows_.load(); }
  int max_in_flight() const { return max_in_flight_.load(); }
  long busy_sent() const { return busy_sent_.load(); }
  long temperature_reports_sent() const { return temps_sent_.load(); }

 private:
  void serve();
  void handle_client(int fd);

  MarlinSimulatorOptions options_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::function<void()> on_drop_;
  std::vector<std::string> executed_;
  std::atomic<long> resends_{0}, checksum_errors_{0}, out_of_order_{0}, overflows_{0};
  std::atomic<long> busy_sent_{0}, temps_sent_{0};
  std::atomic<int> max_in_flight_{0};
};

}  // namespace cs::printer
