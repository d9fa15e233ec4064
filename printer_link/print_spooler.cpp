#include "printer_link/print_spooler.h"

namespace cs::printer {

PrintSpooler::PrintSpooler(JobQueue& queue, PrinterDriver& driver, Options options)
    : queue_(queue), driver_(driver), options_(options) {}

PrintSpooler::Step PrintSpooler::step() {
  if (auto job = queue_.cancel_requested(); job && job->state != JobState::kSending)
    return cancel_at_printer(*job);
  if (auto job = queue_.in_flight()) return track(*job);
  if (auto job = queue_.next_to_send()) return send(*job);
  return Step::kIdle;
}

void PrintSpooler::record(const Job& job, JobState to, const std::string& message,
                          int printer_job_id) {
  (void)queue_.transition(job.id, to, message, printer_job_id);
}

PrintSpooler::Step PrintSpooler::track(const Job& job) {
  const auto status = driver_.job_status(job.printer_job_id);
  if (!status && (status.error().code == DriverErrc::kNoPrinter ||
                  status.error().code == DriverErrc::kTransport)) {
    // Unplugged or not answering: keep the state, the printer may still be printing it.
    staff_message_ = "Printer not reachable: " + status.error().message;
    condition_ = PrinterCondition::kOffline;
    if (++tracking_failures_ < options_.max_tracking_failures) return Step::kTracking;
    tracking_failures_ = 0;
    record(job, JobState::kInterrupted,
           "printer unreachable while printing: check it, then reprint or dismiss");
    return Step::kFinished;
  }
  tracking_failures_ = 0;
  if (!status) {  // e.g. not-found: the printer restarted and forgot the job
    record(job, JobState::kInterrupted, "printer lost the job: " + status.error().message);
    return Step::kFinished;
  }
  const std::string message = status->message;
  switch (status->phase) {
    case JobPhase::kPending:
    case JobPhase::kHeld:
      return Step::kTracking;
    case JobPhase::kProcessing:
    case JobPhase::kStopped:
      if (job.state == JobState::kSent) record(job, JobState::kPrinting, message);
      return Step::kTracking;
    case JobPhase::kCompleted:
      record(job, JobState::kDone, message);
      return Step::kFinished;
    case JobPhase::kCanceled:
      record(job, JobState::kCancelled, "cancelled at the printer");
      return Step::kFinished;
    case JobPhase::kAborted: {
      // The printer gave up: say why (its reasons tell staff what to fix).
      std::string why = message;
      if (const auto printer = driver_.query();
          printer && printer->condition != PrinterCondition::kReady) {
        why = printer->staff_message;
        condition_ = printer->condition;
        staff_message_ = printer->staff_message;
      }
      record(job, JobState::kFailed, why.empty() ? "aborted by printer" : why);
      return Step::kFinished;
    }
  }
  return Step::kTracking;
}

PrintSpooler::Step PrintSpooler::send(const Job& job) {
  const auto printer = driver_.query();
  if (!printer) {
    staff_message_ = "Printer not reachable: " + printer.error().message;
    condition_ = PrinterCondition::kOffline;
    return Step::kWaitingForPrinter;
  }
  condition_ = printer->condition;
  staff_message_ = printer->staff_message;
  if (!printer->supports_3mf) {
    staff_message_ = "This printer does not accept 3MF models";
    return Step::kWaitingForPrinter;
  }
  if (printer->condition != PrinterCondition::kReady || !printer->accepting_jobs)
    return Step::kWaitingForPrinter;
  JobTicket ticket;  // the 3D job template keeps the kiosk's defaults (printer_driver.h)
  ticket.job_name = job.claim_code;
  ticket.document_path = job.model_path;
  ticket.toy_has_plinth = job.toy.plinth;  // its own base: no brim under it
  if (const auto valid = driver_.validate(ticket); !valid) {
    const DriverError& err = valid.error();
    if (err.code == DriverErrc::kNoPrinter || err.code == DriverErrc::kTransport ||
        err.code == DriverErrc::kNotReady) {
      staff_message_ = err.message;
      return Step::kWaitingForPrinter;
    }
    record(job, JobState::kFailed, "printer refused the job: " + err.message);
    return Step::kFinished;
  }
  if (const auto sending = queue_.transition(job.id, JobState::kSending); !sending) {
    staff_message_ = "queue: " + sending.error().message;
    return Step::kError;
  }
  const auto submitted = driver_.submit(ticket);
  if (submitted) {
    record(job, JobState::kSent, "", *submitted);
    return Step::kSent;
  }
  auto now = queue_.get(job.id);
  if (now && now->cancel_requested) {  // staff cancelled it while it was being sent
    record(job, JobState::kCancelled,
           "cancelled by staff while sending (pending USB transfers cancelled)");
    staff_message_ = "job " + std::to_string(job.id) + " cancelled";
    return Step::kFinished;
  }
  const DriverError& err = submitted.error();
  switch (err.code) {
    case DriverErrc::kNoPrinter:
    case DriverErrc::kNotReady:  // nothing reached the printer: try again later
      record(job, JobState::kQueued, err.message);
      staff_message_ = err.message;
      return Step::kWaitingForPrinter;
    case DriverErrc::kTransport:  // part of it may be at the printer: staff decide
      record(job, JobState::kInterrupted,
             "connection lost while sending: check the printer, then reprint or dismiss");
      staff_message_ = err.message;
      return Step::kFinished;
    default:
      record(job, JobState::kFailed, err.message);
      return Step::kFinished;
  }
}

PrintSpooler::Step PrintSpooler::cancel_at_printer(const Job& job) {
  if (job.printer_job_id > 0) {
    const auto cancelled = driver_.cancel(job.printer_job_id);
    if (!cancelled && (cancelled.error().code == DriverErrc::kNoPrinter ||
                       cancelled.error().code == DriverErrc::kTransport)) {
      staff_message_ = "cancel waits for the printer: " + cancelled.error().message;
      condition_ = PrinterCondition::kOffline;
      return Step::kWaitingForPrinter;  // the request stays; tried again next step
    }
    if (!cancelled) {  // refused: the job ended at the printer first; record how
      const auto status = driver_.job_status(job.printer_job_id);
      if (status && status->phase == JobPhase::kCompleted) {
        record(job, JobState::kDone, "finished before the cancel reached it");
        return Step::kFinished;
      }
    }
  }
  record(job, JobState::kCancelled, "cancelled by staff");
  staff_message_ = "job " + std::to_string(job.id) + " cancelled";
  return Step::kFinished;
}

bool PrintSpooler::abort_if_cancel_requested(const JobQueue& queue, PrinterDriver& driver) {
  auto job = queue.cancel_requested();
  if (!job || job->state != JobState::kSending) return false;
  driver.abort_exchange();
  return true;
}

cs::Expected<void, QueueError> PrintSpooler::cancel(int64_t job_id) {
  auto job = queue_.get(job_id);
  if (!job) return queue_error(QueueErrc::kNotFound, "no such job");
  if ((job->state == JobState::kSent || job->state == JobState::kPrinting) &&
      job->printer_job_id > 0) {
    const auto cancelled = driver_.cancel(job->printer_job_id);
    if (!cancelled && cancelled.error().code != DriverErrc::kRefused)  // already finished there
      return queue_error(QueueErrc::kIo,
                         "printer did not take the cancel: " + cancelled.error().message);
  }
  return queue_.transition(job_id, JobState::kCancelled, "cancelled by staff");
}

}  // namespace cs::printer
