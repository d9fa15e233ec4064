#include "firmware_host/printer_service.h"

#include "printer_link/print_spooler.h"

namespace cs::kiosk {
using printer::JobState;

PrinterService::PrinterService(const KioskConfig& config, DriverFactory make_driver)
    : config_(config), make_driver_(std::move(make_driver)) {}

PrinterService::~PrinterService() { stop(); }

bool PrinterService::open_queue(std::string* error) {
  auto opened = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite");
  if (!opened) {
    queue_.reset();
    if (error) *error = opened.error().message;
    return false;
  }
  queue_ = std::move(opened).value();
  queue_->recover_after_restart();  // a job left in `sending` becomes interrupted
  return true;
}

void PrinterService::start_threads() {
  stopping_ = false;
  printer_thread_ = std::thread([this] { printer_loop(); });
  cancel_thread_ = std::thread([this] { cancel_watch_loop(); });
}

void PrinterService::stop() {
  stopping_ = true;
  if (printer_thread_.joinable()) printer_thread_.join();
  if (cancel_thread_.joinable()) cancel_thread_.join();
}

void PrinterService::cancel_watch_loop() {
  auto opened = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite");
  if (!opened) return;  // the printer thread reports the queue problem
  const std::unique_ptr<printer::JobQueue>& queue = *opened;
  while (!stopping_) {
    {
      std::lock_guard lock(driver_mutex_);
      if (driver_) printer::PrintSpooler::abort_if_cancel_requested(*queue, *driver_);
    }
    for (int i = 0; i < 2 && !stopping_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void PrinterService::refresh_build_volume(printer::PrinterDriver& driver, bool idle) {
  // PWG 5100.21 printer-volume-supported, for the build's fit check.
  const auto now = std::chrono::steady_clock::now();
  const auto every = have_volume_ ? std::chrono::seconds(60) : std::chrono::seconds(2);
  if (!idle || now - last_volume_query_ <= every) return;
  last_volume_query_ = now;
  const auto status = driver.query();
  if (!status) return;
  have_volume_ = true;
  std::lock_guard lock(status_mutex_);
  printer_volume_mm_ = {static_cast<double>(status->three_d.volume_x_mm),
                        static_cast<double>(status->three_d.volume_y_mm),
                        static_cast<double>(status->three_d.volume_z_mm)};
}

void PrinterService::printer_loop() {
  auto opened = printer::JobQueue::open(config_.state_dir + "/jobs.sqlite");
  auto made = make_driver_ ? make_driver_()
                           : cs::Expected<std::shared_ptr<printer::PrinterDriver>, std::string>(
                                 cs::Unexpected(std::string("no printer driver")));
  if (!opened || !made) {
    set_status("printer: cannot start (" + (opened ? made.error() : opened.error().message) + ")");
    return;
  }
  std::unique_ptr<printer::JobQueue> queue = std::move(opened).value();
  std::shared_ptr<printer::PrinterDriver> driver = *made;
  {
    std::lock_guard lock(driver_mutex_);
    driver_ = driver;
  }
  printer::PrintSpooler spooler(*queue, *driver);
  while (!stopping_) {
    const auto step = spooler.step();
    refresh_build_volume(*driver, step == printer::PrintSpooler::Step::kIdle);
    set_status(std::string("printer: ") + printer::to_string(spooler.condition()) +
               (spooler.staff_message().empty() ? "" : " - " + spooler.staff_message()));
    const bool busy = step == printer::PrintSpooler::Step::kSent ||
                      step == printer::PrintSpooler::Step::kTracking ||
                      step == printer::PrintSpooler::Step::kFinished;
    for (int i = 0; i < (busy ? 2 : 5) && !stopping_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::lock_guard lock(driver_mutex_);
  driver_.reset();
}

void PrinterService::set_status(std::string status) {
  std::lock_guard lock(status_mutex_);
  status_ = std::move(status);
}

std::string PrinterService::status() const {
  std::lock_guard lock(status_mutex_);
  return status_;
}

std::array<double, 3> PrinterService::build_volume() const {
  std::lock_guard lock(status_mutex_);
  if (printer_volume_mm_[0] > 0 && printer_volume_mm_[1] > 0 && printer_volume_mm_[2] > 0)
    return printer_volume_mm_;
  return {config_.printer_build_volume_mm[0], config_.printer_build_volume_mm[1],
          config_.printer_build_volume_mm[2]};
}

std::optional<printer::Job> PrinterService::job(int64_t id) const {
  return with_queue([&](printer::JobQueue& q) { return q.get(id); });
}

std::vector<printer::Job> PrinterService::jobs() const {
  return with_queue([](printer::JobQueue& q) { return q.list(); });
}

bool PrinterService::wait_until_idle(std::chrono::milliseconds timeout,
                                     const std::function<void()>& on_wait) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    bool active = false;
    for (const auto& j : jobs())
      active |= (j.state == JobState::kQueued && j.approved) || j.state == JobState::kSending ||
                j.state == JobState::kSent || j.state == JobState::kPrinting;
    if (!active) return true;
    if (on_wait) on_wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace cs::kiosk
