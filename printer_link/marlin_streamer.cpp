#include "printer_link/marlin_streamer.h"

#include <deque>
#include <map>

namespace cs::printer {

const char* to_string(StreamState state) {
  switch (state) {
    case StreamState::kHandshake:
      return "handshake";
    case StreamState::kStreaming:
      return "streaming";
    case StreamState::kPaused:
      return "paused";
    case StreamState::kCancelling:
      return "cancelling";
    case StreamState::kDone:
      return "done";
    case StreamState::kCancelled:
      return "cancelled";
    case StreamState::kFailed:
      return "failed";
    case StreamState::kInterrupted:
      return "interrupted";
    case StreamState::kNoPrinter:
      return "no_printer";
  }
  return "unknown";
}

bool stream_state_final(StreamState state) {
  return state == StreamState::kDone || state == StreamState::kCancelled ||
         state == StreamState::kFailed || state == StreamState::kInterrupted ||
         state == StreamState::kNoPrinter;
}

StreamProgress MarlinStreamer::progress() const {
  std::lock_guard lock(mutex_);
  return progress_;
}

void MarlinStreamer::set_state(StreamState state, const std::string& message) {
  std::lock_guard lock(mutex_);
  progress_.state = state;
  if (!message.empty()) progress_.message = message;
}

StreamProgress MarlinStreamer::run(UsbDevice& link, const GcodeProgram& program) {
  using Clock = std::chrono::steady_clock;
  struct Line {
    std::string command;
    bool program = false;
  };
  // The history: index == line number. Line 0 resets the printer's numbering.
  std::vector<Line> lines;
  lines.reserve(program.commands.size() + 1 + options_.cancel_sequence.size());
  lines.push_back({"M110 N0", false});
  for (const std::string& c : program.commands) lines.push_back({c, true});
  {
    std::lock_guard lock(mutex_);
    progress_ = {};
    progress_.total_lines = static_cast<long>(program.commands.size());
  }

  struct InFlight {
    long number;  // -1: an unnumbered probe
    int epoch;    // lines sent before the latest rewind belong to an older epoch
    bool rejected = false;
  };
  std::deque<InFlight> in_flight;
  std::map<long, int> resends_of;
  long next = 0;
  int epoch = 0;
  bool handshake_done = false, probed = false;
  StreamState state = StreamState::kHandshake;
  std::string rx;
  auto last_rx = Clock::now();
  const auto handshake_deadline = Clock::now() + options_.handshake_timeout;

  auto finish = [&](StreamState end, const std::string& message) {
    set_state(end, message);
    return progress();
  };
  auto link_lost = [&](UsbStatus status) {
    const std::string why = std::string("USB link lost (") + to_string(status) + ")";
    if (!handshake_done) return finish(StreamState::kNoPrinter, why + " before printing");
    return finish(StreamState::kInterrupted,
                  why + " after " + std::to_string(progress().acked_lines) + " of " +
                      std::to_string(progress().total_lines) + " lines: not resumed");
  };
  auto send = [&](const std::string& text) {
    const std::string bytes = text + "\n";
    return write_all(link, std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()),
                     options_.write_timeout, options_.write_timeout * 4);
  };

  set_state(state);
  uint8_t buffer[512];
  for (;;) {
    // Controls.
    if (cancel_requested_ && (state == StreamState::kStreaming || state == StreamState::kPaused)) {
      // Unsent program lines are dropped; the cancel sequence continues the numbering.
      lines.resize(static_cast<std::size_t>(next));
      for (const std::string& c : options_.cancel_sequence) lines.push_back({c, false});
      state = StreamState::kCancelling;
      set_state(state);
    } else if (cancel_requested_ && state == StreamState::kHandshake) {
      return finish(StreamState::kCancelled, "cancelled before printing");
    }
    if (state == StreamState::kStreaming && pause_requested_) {
      state = StreamState::kPaused;
      set_state(state);
    } else if (state == StreamState::kPaused && !pause_requested_) {
      state = StreamState::kStreaming;
      set_state(state);
    }

    // Send while the printer's buffer has room.
    const bool may_send = state == StreamState::kStreaming || state == StreamState::kCancelling ||
                          (state == StreamState::kHandshake && next == 0);
    while (may_send && static_cast<int>(in_flight.size()) < options_.window &&
           next < static_cast<long>(lines.size())) {
      const UsbTransfer t = send(numbered_line(next, lines[next].command));
      if (t.status != UsbStatus::kOk) return link_lost(t.status);
      in_flight.push_back({next, epoch});
      ++next;
      if (state == StreamState::kHandshake) break;
    }
    {
      std::lock_guard lock(mutex_);
      progress_.max_in_flight = std::max(progress_.max_in_flight, int(in_flight.size()));
    }

    // Read what the printer said.
    const UsbTransfer r = link.bulk_read(buffer, options_.read_timeout);
    if (r.status == UsbStatus::kStall) {
      if (link.clear_halt(link.id().interface.bulk_in) != UsbStatus::kOk)
        return link_lost(UsbStatus::kStall);
    } else if (r.status != UsbStatus::kOk && r.status != UsbStatus::kTimeout) {
      return link_lost(r.status);
    }
    rx.append(reinterpret_cast<const char*>(buffer), r.transferred);
    std::size_t nl;
    while ((nl = rx.find('\n')) != std::string::npos) {
      const MarlinReply reply = parse_marlin_reply(std::string_view(rx).substr(0, nl));
      rx.erase(0, nl + 1);
      if (reply.text.empty()) continue;
      last_rx = Clock::now();
      probed = false;
      if (reply.temperature) {
        std::lock_guard lock(mutex_);
        progress_.temperature = reply.temperature;
      }
      switch (reply.kind) {
        case MarlinReply::kOk: {
          if (in_flight.empty()) break;  // an ok we did not ask for
          const InFlight done = in_flight.front();
          in_flight.pop_front();
          if (done.rejected || done.number < 0) break;
          if (done.number == 0 && !handshake_done) {
            handshake_done = true;
            state = StreamState::kStreaming;
            set_state(state);
          }
          if (lines[done.number].program) {
            std::lock_guard lock(mutex_);
            ++progress_.acked_lines;
          }
          break;
        }
        case MarlinReply::kResend: {
          const bool stale = !in_flight.empty() && in_flight.front().epoch != epoch;
          if (!in_flight.empty()) in_flight.front().rejected = true;
          if (stale) break;  // sent before the last rewind: already being resent
          const long wanted = reply.resend_line;
          if (wanted < 0 || wanted > next)
            return finish(StreamState::kInterrupted, "printer asked for line " +
                                                         std::to_string(wanted) +
                                                         ", which was never sent: not resumed");
          if (++resends_of[wanted] > options_.max_resends_per_line)
            return finish(StreamState::kInterrupted,
                          "line " + std::to_string(wanted) + " resent " +
                              std::to_string(options_.max_resends_per_line) +
                              " times: the link is too noisy, not resumed");
          ++epoch;
          next = wanted;
          std::lock_guard lock(mutex_);
          ++progress_.resends;
          break;
        }
        case MarlinReply::kBusy: {
          std::lock_guard lock(mutex_);
          ++progress_.busy_reports;
          break;
        }
        case MarlinReply::kTemperature: {
          std::lock_guard lock(mutex_);
          ++progress_.temperature_reports;
          break;
        }
        case MarlinReply::kStart:
          if (handshake_done)
            return finish(StreamState::kInterrupted,
                          "printer restarted during the job: not resumed");
          break;
        case MarlinReply::kFatalError:
          return finish(StreamState::kFailed, "printer error: " + reply.text);
        case MarlinReply::kCommError:  // a Resend: follows
        case MarlinReply::kOther:
          break;
      }
    }

    // End conditions and timeouts.
    const auto now = Clock::now();
    if (state == StreamState::kHandshake && now > handshake_deadline)
      return finish(StreamState::kNoPrinter, "printer did not answer M110 (no Marlin firmware?)");
    const bool all_taken = next == static_cast<long>(lines.size()) && in_flight.empty();
    if (all_taken && state == StreamState::kStreaming)
      return finish(StreamState::kDone,
                    "all " + std::to_string(progress().total_lines) + " lines acknowledged");
    if (all_taken && state == StreamState::kCancelling)
      return finish(StreamState::kCancelled, "cancelled; cancel sequence acknowledged");
    if (!in_flight.empty() && now - last_rx > options_.response_timeout) {
      if (probed)
        return finish(StreamState::kInterrupted, "printer stopped answering after " +
                                                     std::to_string(progress().acked_lines) +
                                                     " lines: not resumed");
      // A lost "ok" would stall the window for ever: ask for a temperature to get one.
      const UsbTransfer t = send("M105");
      if (t.status != UsbStatus::kOk) return link_lost(t.status);
      in_flight.push_back({-1, epoch});
      probed = true;
      last_rx = now;
    }
  }
}

}  // namespace cs::printer
