// Moves jobs from the queue to the printer, one at a time, and tracks them to the end.
// Each step() does at most one exchange with the printer and one queue transition, so the
// database always says where a job is; a process killed between steps restarts from it.
#pragma once

#include <string>

#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"

namespace cs::printer {

class PrintSpooler {
 public:
  struct Options {
    int max_tracking_failures = 600;  // steps without an answer before a job is interrupted
  };
  enum class Step { kIdle, kWaitingForPrinter, kSent, kTracking, kFinished, kError };

  PrintSpooler(JobQueue& queue, PrinterDriver& driver, Options options);
  PrintSpooler(JobQueue& queue, PrinterDriver& driver) : PrintSpooler(queue, driver, Options{}) {}

  Step step();
  // Staff: cancel a job; a job at the printer is cancelled there first. (From another
  // process: JobQueue::request_cancel, which step() then carries out.)
  cs::Expected<void, QueueError> cancel(int64_t job_id);
  // From another thread, while step() is sending `job_id`: if staff asked to cancel it,
  // abandons the send (the pending USB transfers are cancelled); step() records the cancel.
  // Needs its own queue connection (`queue`). Returns true if it aborted.
  static bool abort_if_cancel_requested(const JobQueue& queue, PrinterDriver& driver);
  // One line for the staff screen: the printer's condition or the last problem.
  const std::string& staff_message() const { return staff_message_; }
  PrinterCondition condition() const { return condition_; }

 private:
  Step track(const Job& job);
  Step send(const Job& job);
  Step cancel_at_printer(const Job& job);  // a job staff asked to cancel
  // Moves the job on in the queue. A failed write leaves the job where it was, and the next
  // step() takes it up from there.
  void record(const Job& job, JobState to, const std::string& message, int printer_job_id = 0);

  JobQueue& queue_;
  PrinterDriver& driver_;
  Options options_;
  int tracking_failures_ = 0;
  std::string staff_message_;
  PrinterCondition condition_ = PrinterCondition::kOffline;
};

}  // namespace cs::printer
