// The print side of the kiosk: the job queue, the printer thread (the spooler over the printer
// link) and the cancel watch. Sessions queue jobs through it; staff commands act on its queue.
//
// Threads: the printer thread and the cancel-watch thread each open their own connection to the
// queue; the session thread's connection is with_queue()'s, under its lock.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/expected.h"
#include "firmware_host/kiosk_config.h"
#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"

namespace cs::kiosk {

class PrinterService {
 public:
  // The printer, made on the printer thread when it starts; an error message for the status
  // line when there is none.
  using DriverFactory =
      std::function<cs::Expected<std::shared_ptr<printer::PrinterDriver>, std::string>()>;
  PrinterService(const KioskConfig& config, DriverFactory make_driver);
  ~PrinterService();
  PrinterService(const PrinterService&) = delete;
  PrinterService& operator=(const PrinterService&) = delete;

  // Opens the queue (a job left in `sending` by a crash becomes interrupted). start_threads()
  // then starts the printer and the cancel watch: between the two, a restored session may
  // queue its job.
  bool open_queue(std::string* error);
  void start_threads();
  void stop();

  // `f(JobQueue&)` on the session thread's connection, under its lock.
  template <class F>
  auto with_queue(F&& f) const {
    std::lock_guard lock(queue_mutex_);
    return f(*queue_);
  }
  std::optional<printer::Job> job(int64_t id) const;
  std::vector<printer::Job> jobs() const;
  // Waits until no job is queued (approved), sending, sent or printing, or the timeout;
  // `on_wait` runs between checks (the watchdog heartbeat).
  bool wait_until_idle(std::chrono::milliseconds timeout, const std::function<void()>& on_wait);

  // The printer's printer-volume-supported, else printer.build_volume_mm; 0s = unknown.
  std::array<double, 3> build_volume() const;
  // "printer: <condition>[ - <staff message>]".
  std::string status() const;

 private:
  void printer_loop();
  // The build volume, asked once the printer answers, then every minute while it is idle.
  void refresh_build_volume(printer::PrinterDriver& driver, bool idle);
  // Staff cancels from another process land in the queue; while the printer thread is busy
  // sending that job, this thread aborts the send (pending USB transfers are cancelled).
  void cancel_watch_loop();
  void set_status(std::string status);

  const KioskConfig& config_;
  DriverFactory make_driver_;
  std::unique_ptr<printer::JobQueue> queue_;
  mutable std::mutex queue_mutex_;
  std::thread printer_thread_, cancel_thread_;
  std::mutex driver_mutex_;
  std::shared_ptr<printer::PrinterDriver> driver_;  // the printer thread's, while it runs
  std::atomic<bool> stopping_{false};
  mutable std::mutex status_mutex_;
  std::string status_ = "printer: starting";          // under status_mutex_
  std::array<double, 3> printer_volume_mm_{0, 0, 0};  // under status_mutex_
  std::chrono::steady_clock::time_point last_volume_query_{};
  bool have_volume_ = false;
};

}  // namespace cs::kiosk
