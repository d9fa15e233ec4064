// Streams a G-code program to a Marlin printer over a serial link (the bulk endpoints of a
// CDC-ACM data interface, or the fake USB backend). Every line goes out as
// `N<n> <cmd>*<xor>` after an `M110 N0` that resets numbering; at most `window` lines are
// unacknowledged (the printer's command buffer); `Resend:`/`rs` rewinds to that line from the
// history; `busy:` and temperature reports keep the link alive. Runs to one end state:
//
//   handshake -> streaming <-> paused
//       |            |  \-> cancelling -> cancelled   (cancel sequence sent and acknowledged)
//       |            +--> done                         (every line acknowledged)
//       |            +--> failed       (printer reported a fatal error)
//       |            +--> interrupted  (link lost, printer silent, reset, resend storm)
//       +--> no_printer (nothing was printed: the link or handshake failed)
//
// `interrupted` means part of the job was printed: never resumed automatically.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "printer_link/marlin_protocol.h"
#include "printer_link/usb_backend.h"

namespace cs::printer {

struct MarlinStreamOptions {
  int window = 4;  // unacknowledged lines at most: the printer's BUFSIZE
  std::chrono::milliseconds handshake_timeout{5000};
  // Silence while lines are in flight: probe with M105 once, then give up.
  std::chrono::milliseconds response_timeout{30000};
  int max_resends_per_line = 8;
  std::chrono::milliseconds read_timeout{5};  // one bulk IN poll
  std::chrono::milliseconds write_timeout{1000};
  std::vector<std::string> cancel_sequence = {"M108", "M104 S0",     "M140 S0", "M107",
                                              "G91",  "G1 Z10 F600", "G90",     "M84"};
};

enum class StreamState {
  kHandshake,
  kStreaming,
  kPaused,
  kCancelling,
  kDone,
  kCancelled,
  kFailed,
  kInterrupted,
  kNoPrinter
};
const char* to_string(StreamState state);
bool stream_state_final(StreamState state);

struct StreamProgress {
  StreamState state = StreamState::kHandshake;
  long total_lines = 0;  // program commands
  long acked_lines = 0;  // program commands the printer took
  long resends = 0;      // resend requests acted on
  long busy_reports = 0;
  long temperature_reports = 0;
  std::optional<TemperatureReport> temperature;
  int max_in_flight = 0;
  std::string message;  // why it ended, for staff
};

class MarlinStreamer {
 public:
  explicit MarlinStreamer(MarlinStreamOptions options = {}) : options_(std::move(options)) {}

  // Blocks until the program ends in a final state; returns the last progress.
  StreamProgress run(UsbDevice& link, const GcodeProgram& program);

  // Thread-safe controls while run() is active on another thread.
  void pause() { pause_requested_ = true; }
  void resume() { pause_requested_ = false; }
  void cancel() { cancel_requested_ = true; }
  StreamProgress progress() const;

 private:
  class Run;  // the state of one run() and its steps (marlin_streamer.cpp)
  void set_state(StreamState state, const std::string& message = {});
  MarlinStreamOptions options_;
  std::atomic<bool> pause_requested_{false}, cancel_requested_{false};
  mutable std::mutex mutex_;
  StreamProgress progress_;
};

}  // namespace cs::printer
