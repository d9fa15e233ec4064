#include "printer_link/sim/fake_usb_backend.h"

#include "printer_link/cdc_acm_port.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <thread>

namespace cs::printer {

std::vector<uint8_t> ipp_usb_config_descriptor(uint16_t max_packet) {
  const uint8_t lo = max_packet & 0xff, hi = max_packet >> 8;
  std::vector<uint8_t> d = {
      9, 2, 0,    0, 1,  1,  0, 0xc0, 50,  // configuration, 1 interface, value 1
      9, 4, 0,    0, 2,  7,  1, 4,    0,   // interface 0 alt 0: class 7/1/4, 2 endpoints
      7, 5, 0x81, 2, lo, hi, 0,            // bulk IN 0x81
      7, 5, 0x02, 2, lo, hi, 0,            // bulk OUT 0x02
  };
  d[2] = static_cast<uint8_t>(d.size());
  return d;
}

FakePrinter::FakePrinter(std::string peer_host, int peer_port)
    : peer_host_(std::move(peer_host)),
      peer_port_(peer_port),
      descriptors_(ipp_usb_config_descriptor()) {}

void FakePrinter::set_descriptors(std::vector<uint8_t> raw) {
  std::lock_guard lock(mutex_);
  descriptors_ = std::move(raw);
}

UsbDeviceId FakePrinter::id_locked() const {
  UsbDeviceId id;
  id.bus = 1;
  id.address = address_;
  id.vendor = 0x1d50;
  id.product = 0x3d3d;
  id.serial = "FAKE-3D-0001";
  return id;
}

void FakePrinter::unplug() {
  std::lock_guard lock(mutex_);
  if (!plugged_) return;
  plugged_ = false;
  ++generation_;
  claimed_ = false;
  events_.push_back({HotplugEvent::kLeft, id_locked()});
}

void FakePrinter::plug() {
  std::lock_guard lock(mutex_);
  if (plugged_) return;
  plugged_ = true;
  ++address_;
  halted_in_ = halted_out_ = false;
  events_.push_back({HotplugEvent::kArrived, id_locked()});
}

void FakePrinter::unplug_at_out_byte(std::size_t offset) {
  std::lock_guard lock(mutex_);
  unplug_at_ = offset;
}
void FakePrinter::stall_at_out_byte(std::size_t offset) {
  std::lock_guard lock(mutex_);
  stall_at_ = offset;
}
void FakePrinter::timeout_at_out_byte(std::size_t offset) {
  std::lock_guard lock(mutex_);
  timeout_at_ = offset;
}
void FakePrinter::stall_next_read() {
  std::lock_guard lock(mutex_);
  stall_next_read_ = true;
}
void FakePrinter::set_write_delay(std::chrono::milliseconds delay) {
  std::lock_guard lock(mutex_);
  write_delay_ = delay;
}
bool FakePrinter::plugged() const {
  std::lock_guard lock(mutex_);
  return plugged_;
}

// One open handle on a FakePrinter. The TCP connection to the peer is the printer's
// "firmware" side; its fd number stays the same for the handle's life (reconnects dup2 onto
// it), so the reading thread never polls a recycled descriptor.
class FakeUsbDevice final : public UsbDevice {
 public:
  FakeUsbDevice(std::shared_ptr<FakePrinter> printer, UsbDeviceId id, int generation)
      : printer_(std::move(printer)), id_(std::move(id)), generation_(generation) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);  // placeholder until connected
  }
  ~FakeUsbDevice() override {
    {
      std::lock_guard lock(printer_->mutex_);
      if (printer_->generation_ == generation_) printer_->claimed_ = false;
    }
    ::close(fd_);
  }
  const UsbDeviceId& id() const override { return id_; }

  UsbTransfer bulk_write(std::span<const uint8_t> data,
                         std::chrono::milliseconds /*timeout*/) override {
    const uint64_t started = cancels();
    std::chrono::milliseconds delay;
    {
      std::lock_guard lock(printer_->mutex_);
      delay = printer_->write_delay_;
    }
    // The slow link: the transfer is in flight for `delay`; a cancel ends it with nothing sent.
    if (delay.count() > 0 && cancelled_within(started, delay)) return {UsbStatus::kCancelled, 0};
    std::unique_lock lock(printer_->mutex_);
    if (!alive_locked()) return {UsbStatus::kNoDevice, 0};
    if (printer_->halted_out_) return {UsbStatus::kStall, 0};
    const std::size_t start = printer_->bytes_out_;
    const std::size_t end = start + data.size();
    std::size_t n = data.size();
    UsbStatus fault = UsbStatus::kOk;
    auto cut = [&](std::size_t& at, UsbStatus why) {
      if (at != FakePrinter::kNever && at >= start && at < end && at - start < n) {
        n = at - start;
        fault = why;
      }
    };
    cut(printer_->unplug_at_, UsbStatus::kNoDevice);
    cut(printer_->stall_at_, UsbStatus::kStall);
    cut(printer_->timeout_at_, UsbStatus::kTimeout);
    if (n > 0 && !send_all_locked(data.first(n))) {
      return {UsbStatus::kIo, 0};
    }
    printer_->bytes_out_ += n;
    if (fault == UsbStatus::kNoDevice) {
      printer_->unplug_at_ = FakePrinter::kNever;
      lock.unlock();
      printer_->unplug();
      ::shutdown(fd_, SHUT_RDWR);
    } else if (fault == UsbStatus::kStall) {
      printer_->stall_at_ = FakePrinter::kNever;
      printer_->halted_out_ = true;
    } else if (fault == UsbStatus::kTimeout) {
      printer_->timeout_at_ = FakePrinter::kNever;
    }
    return {fault, n};
  }

  UsbTransfer bulk_read(std::span<uint8_t> buffer, std::chrono::milliseconds timeout) override {
    const uint64_t started = cancels();
    bool idle = false;
    {
      std::lock_guard lock(printer_->mutex_);
      if (!alive_locked()) return {UsbStatus::kNoDevice, 0};
      if (printer_->stall_next_read_) {
        printer_->stall_next_read_ = false;
        printer_->halted_in_ = true;
      }
      if (printer_->halted_in_) return {UsbStatus::kStall, 0};
      idle = !connected_;
    }
    if (idle) {  // nothing was ever sent, so nothing can come back
      if (cancelled_within(started, std::min(timeout, std::chrono::milliseconds(20))))
        return {UsbStatus::kCancelled, 0};
      return {UsbStatus::kTimeout, 0};
    }
    // Polled in short slices so that a cancel ends the transfer within ~10 ms.
    const auto end = std::chrono::steady_clock::now() + timeout;
    int ready = 0;
    for (;;) {
      if (cancels() != started) return {UsbStatus::kCancelled, 0};
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      pollfd p{fd_, POLLIN, 0};
      ready = ::poll(&p, 1, static_cast<int>(std::clamp<int64_t>(left.count(), 0, 10)));
      if (ready != 0 || left.count() <= 0) break;
    }
    std::lock_guard lock(printer_->mutex_);
    if (!alive_locked()) return {UsbStatus::kNoDevice, 0};
    if (ready <= 0) return {UsbStatus::kTimeout, 0};
    const ssize_t got = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (got > 0) {
      printer_->bytes_in_ += static_cast<std::size_t>(got);
      return {UsbStatus::kOk, static_cast<std::size_t>(got)};
    }
    if (got == 0 || (errno != EAGAIN && errno != EINTR)) {
      connected_ = false;  // the peer closed its side (HTTP idle timeout): reconnect on write
    }
    return {UsbStatus::kTimeout, 0};
  }

  UsbStatus clear_halt(uint8_t endpoint) override {
    std::lock_guard lock(printer_->mutex_);
    if (!alive_locked()) return UsbStatus::kNoDevice;
    if (endpoint == id_.interface.bulk_out)
      printer_->halted_out_ = false;
    else if (endpoint == id_.interface.bulk_in)
      printer_->halted_in_ = false;
    else
      return UsbStatus::kInvalid;
    ++printer_->halts_cleared_;
    return UsbStatus::kOk;
  }

  // A fake transfer on a halted endpoint returns kStall at once, so clear_halt has nothing
  // pending to cancel; cancel_pending ends the delayed writes and waiting reads in flight.
  void cancel_pending() override {
    {
      std::lock_guard lock(cancel_mutex_);
      ++cancel_count_;
    }
    cancel_cv_.notify_all();
  }

 private:
  uint64_t cancels() {
    std::lock_guard lock(cancel_mutex_);
    return cancel_count_;
  }
  // Waits `delay`; true if cancel_pending() was called since `started`.
  bool cancelled_within(uint64_t started, std::chrono::milliseconds delay) {
    std::unique_lock lock(cancel_mutex_);
    return cancel_cv_.wait_for(lock, delay, [&] { return cancel_count_ != started; });
  }

  bool alive_locked() const { return printer_->plugged_ && printer_->generation_ == generation_; }

  bool connect_locked() {
    addrinfo hints{}, *res = nullptr;
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    const std::string port = std::to_string(printer_->peer_port_);
    if (getaddrinfo(printer_->peer_host_.c_str(), port.c_str(), &hints, &res) != 0) return false;
    bool ok = false;
    for (addrinfo* a = res; a && !ok; a = a->ai_next) {
      const int s = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, 0);
      if (s < 0) continue;
      if (::connect(s, a->ai_addr, a->ai_addrlen) == 0) {
        const int one = 1;
        setsockopt(s, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        ::dup2(s, fd_);  // keep the fd number the reader polls
        ok = true;
      }
      ::close(s);
    }
    freeaddrinfo(res);
    connected_ = ok;
    return ok;
  }

  bool send_all_locked(std::span<const uint8_t> data) {
    if (!connected_ && !connect_locked()) return false;
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        // The peer went away between requests: one reconnect, then give up.
        if (sent == 0 && connect_locked()) continue;
        return false;
      }
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  std::shared_ptr<FakePrinter> printer_;
  UsbDeviceId id_;
  int generation_;
  int fd_ = -1;
  bool connected_ = false;
  std::mutex cancel_mutex_;
  std::condition_variable cancel_cv_;
  uint64_t cancel_count_ = 0;
};

void FakeUsbBackend::add_printer(std::shared_ptr<FakePrinter> printer) {
  std::lock_guard lock(mutex_);
  printers_.push_back(std::move(printer));
}

std::vector<UsbDeviceId> FakeUsbBackend::enumerate() {
  std::lock_guard lock(mutex_);
  std::vector<UsbDeviceId> found;
  rejected_.clear();
  for (auto& printer : printers_) {
    std::lock_guard plock(printer->mutex_);
    if (!printer->plugged_) continue;
    UsbDeviceId id = printer->id_locked();
    const auto config = parse_config_descriptor(printer->descriptors_);
    if (!config) {
      rejected_.push_back(id.describe() + ": " + config.error());
      continue;
    }
    std::vector<std::string> why;
    auto interfaces = find_ipp_usb_interfaces(*config, &why);
    if (interfaces.empty()) {
      // A serial (CDC-ACM) printer, e.g. with cdc_acm_config_descriptor().
      auto ports = find_cdc_acm_interfaces(*config, &why);
      for (auto& w : why) rejected_.push_back(id.describe() + ": " + w);
      if (ports.empty()) continue;
      set_cdc_acm_port(ports.front(), &id);
      found.push_back(id);
      continue;
    }
    for (auto& w : why) rejected_.push_back(id.describe() + ": " + w);
    id.interface = interfaces.front();
    found.push_back(id);
  }
  return found;
}

std::vector<std::string> FakeUsbBackend::rejected() const {
  std::lock_guard lock(mutex_);
  return rejected_;
}

cs::Expected<std::unique_ptr<UsbDevice>, UsbStatus> FakeUsbBackend::open(const UsbDeviceId& id) {
  std::lock_guard lock(mutex_);
  for (auto& printer : printers_) {
    std::lock_guard plock(printer->mutex_);
    const UsbDeviceId current = printer->id_locked();
    if (!current.same_device(id)) continue;
    if (!printer->plugged_) break;
    if (printer->claimed_) return cs::Unexpected(UsbStatus::kBusy);
    printer->claimed_ = true;
    return std::make_unique<FakeUsbDevice>(printer, id, printer->generation_);
  }
  return cs::Unexpected(UsbStatus::kNotFound);
}

bool FakeUsbBackend::set_hotplug_callback(HotplugCallback callback) {
  std::lock_guard lock(mutex_);
  callback_ = std::move(callback);
  return true;
}

void FakeUsbBackend::handle_events(std::chrono::milliseconds timeout) {
  std::vector<std::pair<HotplugEvent, UsbDeviceId>> events;
  HotplugCallback callback;
  {
    std::lock_guard lock(mutex_);
    callback = callback_;
    for (auto& printer : printers_) {
      std::lock_guard plock(printer->mutex_);
      for (auto& e : printer->events_) events.push_back(e);
      printer->events_.clear();
    }
  }
  if (events.empty()) {
    std::this_thread::sleep_for(std::min(timeout, std::chrono::milliseconds(10)));
    return;
  }
  if (callback)
    for (auto& [event, id] : events) callback(event, id);
}

}  // namespace cs::printer
