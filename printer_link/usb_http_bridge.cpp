#include "printer_link/usb_http_bridge.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace cs::printer {

cs::Expected<std::unique_ptr<UsbHttpBridge>, std::string> UsbHttpBridge::start(
    std::shared_ptr<UsbDevice> device, const std::string& socket_path, const Options& options) {
  sockaddr_un addr{};
  if (socket_path.size() >= sizeof addr.sun_path)
    return cs::Unexpected("socket path too long: " + socket_path);
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return cs::Unexpected(std::string("socket: ") + std::strerror(errno));
  ::unlink(socket_path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
    std::string why = "bind " + socket_path + ": " + std::strerror(errno);
    ::close(fd);
    return cs::Unexpected(std::move(why));
  }
  const int wake = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  return std::unique_ptr<UsbHttpBridge>(
      new UsbHttpBridge(std::move(device), socket_path, options, fd, wake));
}

UsbHttpBridge::UsbHttpBridge(std::shared_ptr<UsbDevice> device, std::string path,
                             const Options& options, int listen_fd, int wake_fd)
    : device_(std::move(device)),
      path_(std::move(path)),
      options_(options),
      listen_fd_(listen_fd),
      wake_fd_(wake_fd) {
  server_ = std::thread([this] { serve_clients(); });
  pump_ = std::thread([this] { pump_from_device(); });
}

UsbHttpBridge::~UsbHttpBridge() {
  stop_ = true;
  const uint64_t one = 1;
  [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
  server_.join();
  pump_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  ::close(wake_fd_);
  {
    std::lock_guard lock(client_mutex_);
    if (client_fd_ >= 0) ::close(client_fd_);
  }
  ::unlink(path_.c_str());
}

UsbHttpBridge::Stats UsbHttpBridge::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void UsbHttpBridge::fail(UsbStatus status) {
  UsbStatus expected = UsbStatus::kOk;
  failure_.compare_exchange_strong(expected, status);
  // Wake the client: libcups sees the connection drop instead of waiting for a reply.
  std::lock_guard lock(client_mutex_);
  if (client_fd_ >= 0) ::shutdown(client_fd_, SHUT_RDWR);
}

void UsbHttpBridge::cancel() {
  fail(UsbStatus::kCancelled);  // first: no new transfer starts after the ones cancelled
  device_->cancel_pending();
}

void UsbHttpBridge::serve_clients() {
  std::vector<uint8_t> buf(64 * 1024);
  while (!stop_) {
    pollfd p[2] = {{listen_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    if (::poll(p, 2, 200) <= 0 || stop_) continue;
    if (!(p[0].revents & POLLIN)) continue;
    const int client = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) continue;
    if (failure_ != UsbStatus::kOk) {  // the device is gone: refuse at once
      ::close(client);
      continue;
    }
    {
      std::lock_guard lock(client_mutex_);
      client_fd_ = client;
    }
    connection_out_ = 0;
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.connections;
    }
    while (!stop_ && failure_ == UsbStatus::kOk) {
      pollfd q[2] = {{client, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
      if (::poll(q, 2, 200) <= 0) continue;
      if (!(q[0].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = ::recv(client, buf.data(), buf.size(), 0);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;  // libcups closed the connection
      UsbTransfer t =
          write_all(*device_, std::span(buf.data(), static_cast<std::size_t>(got)),
                    options_.write_timeout, options_.write_deadline, options_.max_stalls);
      connection_out_ += t.transferred;
      {
        std::lock_guard lock(stats_mutex_);
        stats_.to_device += t.transferred;
      }
      if (t.status != UsbStatus::kOk) {
        fail(t.status);
        break;
      }
    }
    std::lock_guard lock(client_mutex_);
    ::close(client_fd_);
    client_fd_ = -1;
  }
}

void UsbHttpBridge::pump_from_device() {
  std::vector<uint8_t> buf(64 * 1024);
  int stalls = 0;
  while (!stop_ && failure_ == UsbStatus::kOk) {
    UsbTransfer t = device_->bulk_read(buf, options_.read_timeout);
    if (t.status == UsbStatus::kStall) {
      // A halted IN endpoint: clear it and read on; give up after repeated stalls.
      if (++stalls > options_.max_stalls ||
          device_->clear_halt(device_->id().interface.bulk_in) != UsbStatus::kOk) {
        fail(UsbStatus::kStall);
        return;
      }
      std::lock_guard lock(stats_mutex_);
      ++stats_.stalls_cleared;
      continue;
    }
    if (t.status != UsbStatus::kOk && t.status != UsbStatus::kTimeout) {
      fail(t.status);
      return;
    }
    if (t.transferred == 0) continue;
    stalls = 0;
    std::lock_guard lock(client_mutex_);
    std::size_t sent = 0;
    if (client_fd_ >= 0) {
      while (sent < t.transferred) {
        const ssize_t n = ::send(client_fd_, buf.data() + sent, t.transferred - sent, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        sent += static_cast<std::size_t>(n);
      }
    }
    std::lock_guard slock(stats_mutex_);
    stats_.from_device += t.transferred;
    stats_.dropped += t.transferred - sent;  // a reply nobody waits for any more
  }
}

}  // namespace cs::printer
