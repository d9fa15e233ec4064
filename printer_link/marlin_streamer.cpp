#include "printer_link/marlin_streamer.h"

#include <deque>
#include <map>
#include <optional>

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

// One run() of a program: the history of numbered lines, the lines in flight (the printer's
// command buffer) and the replies read so far. Each step returns the final progress if the run
// ends there, std::nullopt to go on.
class MarlinStreamer::Run {
 public:
  Run(MarlinStreamer& streamer, UsbDevice& link, const GcodeProgram& program);

  // One pass of the loop: controls, send, read and handle replies, end conditions.
  std::optional<StreamProgress> step() {
    if (auto end = apply_controls()) return end;
    if (auto end = send_while_room()) return end;
    if (auto end = read_replies()) return end;
    return check_end_and_timeouts();
  }

 private:
  using Clock = std::chrono::steady_clock;
  struct Line {
    std::string command;
    bool program = false;
  };
  struct InFlight {
    long number;  // -1: an unnumbered probe
    int epoch;    // lines sent before the latest rewind belong to an older epoch
    bool rejected = false;
  };

  std::optional<StreamProgress> apply_controls();
  std::optional<StreamProgress> send_while_room();
  std::optional<StreamProgress> read_replies();
  std::optional<StreamProgress> handle_reply(const MarlinReply& reply);
  std::optional<StreamProgress> take_ok();
  std::optional<StreamProgress> take_resend(const MarlinReply& reply);
  std::optional<StreamProgress> check_end_and_timeouts();

  StreamProgress finish(StreamState end, const std::string& message) {
    streamer_.set_state(end, message);
    return streamer_.progress();
  }
  StreamProgress link_lost(UsbStatus status);
  UsbTransfer send(const std::string& text) {
    const std::string bytes = text + "\n";
    return write_all(link_, std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()),
                     streamer_.options_.write_timeout, streamer_.options_.write_timeout * 4);
  }
  void enter(StreamState state) {
    state_ = state;
    streamer_.set_state(state_);
  }

  MarlinStreamer& streamer_;
  UsbDevice& link_;
  // The history: index == line number. Line 0 resets the printer's numbering.
  std::vector<Line> lines_;
  std::deque<InFlight> in_flight_;
  std::map<long, int> resends_of_;
  long next_ = 0;
  int epoch_ = 0;
  bool handshake_done_ = false, probed_ = false;
  StreamState state_ = StreamState::kHandshake;
  std::string rx_;
  Clock::time_point last_rx_, handshake_deadline_;
};

MarlinStreamer::Run::Run(MarlinStreamer& streamer, UsbDevice& link, const GcodeProgram& program)
    : streamer_(streamer), link_(link) {
  lines_.reserve(program.commands.size() + 1 + streamer_.options_.cancel_sequence.size());
  lines_.push_back({"M110 N0", false});
  for (const std::string& c : program.commands) lines_.push_back({c, true});
  {
    std::lock_guard lock(streamer_.mutex_);
    streamer_.progress_ = {};
    streamer_.progress_.total_lines = static_cast<long>(program.commands.size());
  }
  last_rx_ = Clock::now();
  handshake_deadline_ = Clock::now() + streamer_.options_.handshake_timeout;
}

StreamProgress MarlinStreamer::Run::link_lost(UsbStatus status) {
  const std::string why = std::string("USB link lost (") + to_string(status) + ")";
  if (!handshake_done_) return finish(StreamState::kNoPrinter, why + " before printing");
  return finish(StreamState::kInterrupted,
                why + " after " + std::to_string(streamer_.progress().acked_lines) + " of " +
                    std::to_string(streamer_.progress().total_lines) + " lines: not resumed");
}

// Cancel and pause requests from other threads.
std::optional<StreamProgress> MarlinStreamer::Run::apply_controls() {
  if (streamer_.cancel_requested_ &&
      (state_ == StreamState::kStreaming || state_ == StreamState::kPaused)) {
    // Unsent program lines are dropped; the cancel sequence continues the numbering.
    lines_.resize(static_cast<std::size_t>(next_));
    for (const std::string& c : streamer_.options_.cancel_sequence) lines_.push_back({c, false});
    enter(StreamState::kCancelling);
  } else if (streamer_.cancel_requested_ && state_ == StreamState::kHandshake) {
    return finish(StreamState::kCancelled, "cancelled before printing");
  }
  if (state_ == StreamState::kStreaming && streamer_.pause_requested_) {
    enter(StreamState::kPaused);
  } else if (state_ == StreamState::kPaused && !streamer_.pause_requested_) {
    enter(StreamState::kStreaming);
  }
  return std::nullopt;
}

// Sends while the printer's buffer has room (during the handshake: only M110).
std::optional<StreamProgress> MarlinStreamer::Run::send_while_room() {
  const bool may_send = state_ == StreamState::kStreaming || state_ == StreamState::kCancelling ||
                        (state_ == StreamState::kHandshake && next_ == 0);
  while (may_send && static_cast<int>(in_flight_.size()) < streamer_.options_.window &&
         next_ < static_cast<long>(lines_.size())) {
    const UsbTransfer t = send(numbered_line(next_, lines_[next_].command));
    if (t.status != UsbStatus::kOk) return link_lost(t.status);
    in_flight_.push_back({next_, epoch_});
    ++next_;
    if (state_ == StreamState::kHandshake) break;
  }
  std::lock_guard lock(streamer_.mutex_);
  streamer_.progress_.max_in_flight =
      std::max(streamer_.progress_.max_in_flight, int(in_flight_.size()));
  return std::nullopt;
}

// One bulk IN poll; every complete line of what the printer said is handled.
std::optional<StreamProgress> MarlinStreamer::Run::read_replies() {
  uint8_t buffer[512];
  const UsbTransfer r = link_.bulk_read(buffer, streamer_.options_.read_timeout);
  if (r.status == UsbStatus::kStall) {
    if (link_.clear_halt(link_.id().interface.bulk_in) != UsbStatus::kOk)
      return link_lost(UsbStatus::kStall);
  } else if (r.status != UsbStatus::kOk && r.status != UsbStatus::kTimeout) {
    return link_lost(r.status);
  }
  rx_.append(reinterpret_cast<const char*>(buffer), r.transferred);
  std::size_t nl;
  while ((nl = rx_.find('\n')) != std::string::npos) {
    const MarlinReply reply = parse_marlin_reply(std::string_view(rx_).substr(0, nl));
    rx_.erase(0, nl + 1);
    if (reply.text.empty()) continue;
    if (auto end = handle_reply(reply)) return end;
  }
  return std::nullopt;
}

std::optional<StreamProgress> MarlinStreamer::Run::handle_reply(const MarlinReply& reply) {
  last_rx_ = Clock::now();
  probed_ = false;
  if (reply.temperature) {
    std::lock_guard lock(streamer_.mutex_);
    streamer_.progress_.temperature = reply.temperature;
  }
  switch (reply.kind) {
    case MarlinReply::kOk:
      return take_ok();
    case MarlinReply::kResend:
      return take_resend(reply);
    case MarlinReply::kBusy: {
      std::lock_guard lock(streamer_.mutex_);
      ++streamer_.progress_.busy_reports;
      break;
    }
    case MarlinReply::kTemperature: {
      std::lock_guard lock(streamer_.mutex_);
      ++streamer_.progress_.temperature_reports;
      break;
    }
    case MarlinReply::kStart:
      if (handshake_done_)
        return finish(StreamState::kInterrupted, "printer restarted during the job: not resumed");
      break;
    case MarlinReply::kFatalError:
      return finish(StreamState::kFailed, "printer error: " + reply.text);
    case MarlinReply::kCommError:  // a Resend: follows
    case MarlinReply::kOther:
      break;
  }
  return std::nullopt;
}

// One command taken: frees the oldest slot; the ok of M110 ends the handshake.
std::optional<StreamProgress> MarlinStreamer::Run::take_ok() {
  if (in_flight_.empty()) return std::nullopt;  // an ok we did not ask for
  const InFlight done = in_flight_.front();
  in_flight_.pop_front();
  if (done.rejected || done.number < 0) return std::nullopt;
  if (done.number == 0 && !handshake_done_) {
    handshake_done_ = true;
    enter(StreamState::kStreaming);
  }
  if (lines_[done.number].program) {
    std::lock_guard lock(streamer_.mutex_);
    ++streamer_.progress_.acked_lines;
  }
  return std::nullopt;
}

// The printer wants a line again: rewinds to it, unless the request is stale or hopeless.
std::optional<StreamProgress> MarlinStreamer::Run::take_resend(const MarlinReply& reply) {
  const bool stale = !in_flight_.empty() && in_flight_.front().epoch != epoch_;
  if (!in_flight_.empty()) in_flight_.front().rejected = true;
  if (stale) return std::nullopt;  // sent before the last rewind: already being resent
  const long wanted = reply.resend_line;
  if (wanted < 0 || wanted > next_)
    return finish(StreamState::kInterrupted, "printer asked for line " + std::to_string(wanted) +
                                                 ", which was never sent: not resumed");
  if (++resends_of_[wanted] > streamer_.options_.max_resends_per_line)
    return finish(StreamState::kInterrupted,
                  "line " + std::to_string(wanted) + " resent " +
                      std::to_string(streamer_.options_.max_resends_per_line) +
                      " times: the link is too noisy, not resumed");
  ++epoch_;
  next_ = wanted;
  std::lock_guard lock(streamer_.mutex_);
  ++streamer_.progress_.resends;
  return std::nullopt;
}

// Done, cancelled, no handshake in time; a silent printer is probed once with M105.
std::optional<StreamProgress> MarlinStreamer::Run::check_end_and_timeouts() {
  const auto now = Clock::now();
  if (state_ == StreamState::kHandshake && now > handshake_deadline_)
    return finish(StreamState::kNoPrinter, "printer did not answer M110 (no Marlin firmware?)");
  const bool all_taken = next_ == static_cast<long>(lines_.size()) && in_flight_.empty();
  if (all_taken && state_ == StreamState::kStreaming)
    return finish(StreamState::kDone, "all " + std::to_string(streamer_.progress().total_lines) +
                                          " lines acknowledged");
  if (all_taken && state_ == StreamState::kCancelling)
    return finish(StreamState::kCancelled, "cancelled; cancel sequence acknowledged");
  if (!in_flight_.empty() && now - last_rx_ > streamer_.options_.response_timeout) {
    if (probed_)
      return finish(StreamState::kInterrupted,
                    "printer stopped answering after " +
                        std::to_string(streamer_.progress().acked_lines) + " lines: not resumed");
    // A lost "ok" would stall the window for ever: ask for a temperature to get one.
    const UsbTransfer t = send("M105");
    if (t.status != UsbStatus::kOk) return link_lost(t.status);
    in_flight_.push_back({-1, epoch_});
    probed_ = true;
    last_rx_ = now;
  }
  return std::nullopt;
}

StreamProgress MarlinStreamer::run(UsbDevice& link, const GcodeProgram& program) {
  Run job(*this, link, program);
  set_state(StreamState::kHandshake);
  for (;;)
    if (auto end = job.step()) return *end;
}

}  // namespace cs::printer
