#include "printer_link/sim/marlin_simulator.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <random>

#include "printer_link/marlin_protocol.h"

namespace cs::printer {

MarlinSimulator::MarlinSimulator(MarlinSimulatorOptions options) : options_(options) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) return;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd_, 4) != 0 ||
      ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    return;
  }
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { serve(); });
}

MarlinSimulator::~MarlinSimulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void MarlinSimulator::set_on_drop(std::function<void()> on_drop) {
  std::lock_guard lock(mutex_);
  on_drop_ = std::move(on_drop);
}

std::vector<std::string> MarlinSimulator::executed() const {
  std::lock_guard lock(mutex_);
  return executed_;
}

void MarlinSimulator::serve() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    handle_client(fd);
    ::close(fd);
  }
}

void MarlinSimulator::handle_client(int fd) {
  using Clock = std::chrono::steady_clock;
  auto say = [&](const std::string& line) {
    const std::string out = line + "\n";
    (void)::send(fd, out.data(), out.size(), MSG_NOSIGNAL);
  };
  std::mt19937 rng(options_.seed);
  std::uniform_real_distribution<double> draw(0.0, 1.0);
  std::string rx;
  std::deque<std::string> pending;
  long last_line = 0, taken = 0;
  bool halted = false, silent = false, ok_due = false;
  Clock::time_point busy_until{}, next_busy{}, next_exec = Clock::now();
  Clock::time_point next_temp = Clock::now() + options_.temperature_interval;
  const std::string temperatures = "T:215.0 /215.0 B:60.0 /60.0 @:64 B@:32";
  char buf[512];

  while (!stop_) {
    pollfd p{fd, POLLIN, 0};
    const int wait_ms = pending.empty() || ok_due ? 1 : 0;  // spin only while there is work
    if (::poll(&p, 1, wait_ms) > 0) {
      const ssize_t got = ::recv(fd, buf, sizeof buf, 0);
      if (got <= 0) return;  // the host closed the port
      rx.append(buf, static_cast<std::size_t>(got));
      std::size_t nl;
      while ((nl = rx.find('\n')) != std::string::npos) {
        std::string line = rx.substr(0, nl);
        rx.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        pending.push_back(std::move(line));
        const int in_flight = static_cast<int>(pending.size()) + (ok_due ? 1 : 0);
        if (in_flight > options_.buffer_size) ++overflows_;
        max_in_flight_ = std::max(max_in_flight_.load(), in_flight);
      }
    }
    if (silent || halted) continue;
    const auto now = Clock::now();
    if (options_.temperature_interval.count() > 0 && now >= next_temp) {
      say(temperatures);
      ++temps_sent_;
      next_temp = now + options_.temperature_interval;
    }
    if (ok_due) {  // a long command is running
      if (now < busy_until) {
        if (now >= next_busy) {
          say("echo:busy: processing");
          ++busy_sent_;
          next_busy = now + options_.busy_interval;
        }
        continue;
      }
      ok_due = false;
      say("ok");
    }
    if (pending.empty() || now < next_exec) continue;
    const std::string line = pending.front();
    pending.pop_front();
    next_exec = now + options_.command_time;

    const ReceivedLine r = parse_received_line(line);
    const bool is_m110 = r.command.rfind("M110", 0) == 0;
    auto request_resend = [&](const std::string& why) {
      say("Error:" + why + ", Last Line: " + std::to_string(last_line));
      say("Resend: " + std::to_string(last_line + 1));
      say("ok");
      ++resends_;
    };
    if (r.has_number) {
      if (!is_m110 && r.number != last_line + 1) {
        ++out_of_order_;
        request_resend("Line Number is not Last Line Number+1");
        continue;
      }
      if (!r.has_checksum) {
        request_resend("No Checksum with line number");
        continue;
      }
      const bool corrupt = !is_m110 && options_.resend_rate > 0 && draw(rng) < options_.resend_rate;
      if (!r.checksum_ok || corrupt) {
        ++checksum_errors_;
        request_resend("checksum mismatch");
        continue;
      }
      last_line = r.number;
    } else if (r.has_checksum) {
      request_resend("No Line Number with checksum");
      continue;
    }
    if (is_m110) {
      const std::size_t n = r.command.find('N');
      last_line = n == std::string::npos ? r.number : std::atol(r.command.c_str() + n + 1);
      say("ok");
      continue;
    }
    if (r.has_number && r.number == options_.fatal_error_at_line) {
      say("Error:Printer halted. kill() called!");
      halted = true;
      continue;
    }
    {
      std::lock_guard lock(mutex_);
      executed_.push_back(r.command);
    }
    ++taken;
    if (r.has_number && r.number == options_.drop_link_at_line) {
      std::function<void()> on_drop;
      {
        std::lock_guard lock(mutex_);
        on_drop = on_drop_;
      }
      if (on_drop) on_drop();
      return;  // the caller closes the socket
    }
    if (r.has_number && r.number == options_.silent_from_line) {
      silent = true;
      continue;
    }
    if (r.command.rfind("M105", 0) == 0) {
      say("ok " + temperatures);
    } else if (options_.busy_every > 0 && taken % options_.busy_every == 0) {
      ok_due = true;
      busy_until = now + options_.busy_duration;
      next_busy = now;
    } else {
      say("ok");
    }
  }
}

}  // namespace cs::printer
