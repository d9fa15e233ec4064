// A printer without a protocol: a PrinterDriver that answers from fields the test sets and
// keeps what it was sent. Each submitted job completes at once (as a printer that prints
// instantly would report it).
#pragma once

#include <mutex>
#include <vector>

#include "printer_link/printer_driver.h"

namespace cs::testing {

class StubPrinterDriver final : public printer::PrinterDriver {
 public:
  // A ready PWG 5100.21 printer of this build volume, accepting 3MF.
  explicit StubPrinterDriver(int volume_x_mm = 200, int volume_y_mm = 200, int volume_z_mm = 200) {
    status_.state = 3;
    status_.accepting_jobs = true;
    status_.supports_3mf = true;
    status_.condition = printer::PrinterCondition::kReady;
    status_.three_d.volume_x_mm = volume_x_mm;
    status_.three_d.volume_y_mm = volume_y_mm;
    status_.three_d.volume_z_mm = volume_z_mm;
  }

  cs::Expected<printer::PrinterStatus, printer::DriverError> query() override {
    std::lock_guard lock(mutex_);
    ++queries_;
    return status_;
  }
  cs::Expected<void, printer::DriverError> validate(const printer::JobTicket&) override {
    return {};
  }
  cs::Expected<int, printer::DriverError> submit(const printer::JobTicket& ticket) override {
    std::lock_guard lock(mutex_);
    submitted_.push_back(ticket);
    return static_cast<int>(submitted_.size());
  }
  cs::Expected<printer::PrinterJobStatus, printer::DriverError> job_status(int job_id) override {
    printer::PrinterJobStatus status;
    status.job_id = job_id;
    status.phase = printer::JobPhase::kCompleted;
    return status;
  }
  cs::Expected<void, printer::DriverError> cancel(int) override { return {}; }

  std::vector<printer::JobTicket> submitted() const {
    std::lock_guard lock(mutex_);
    return submitted_;
  }
  int queries() const {
    std::lock_guard lock(mutex_);
    return queries_;
  }

 private:
  mutable std::mutex mutex_;
  printer::PrinterStatus status_;
  std::vector<printer::JobTicket> submitted_;
  int queries_ = 0;
};

}  // namespace cs::testing
