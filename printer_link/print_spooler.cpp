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

PrintSpooler::Step PrintSpooler::track(const Job& job) {
  PrinterJobStatus status;
  DriverError err = driver_.job_status(job.printer_job_id, &status);
  if (err.code == DriverError::kNoPrinter || err.code == DriverError::kTransport) {
    // Unplugged or not answering: keep the state, the printer may still be printing it.
    staff_message_ = "Printer not reachable: " + err.message;
    condition_ = PrinterCondition::kOffline;
    if (++tracking_failures_ < options_.max_tracking_failures) return Step::kTracking;
    tracking_failures_ = 0;
    queue_.transition(job.id, JobState::kInterrupted,
                      "printer unreachable while printing: check it, then reprint or dismiss");
    return Step::kFinished;
  }
  tracking_failures_ = 0;
  if (err) {  // e.g. not-found: the printer restarted and forgot the job
    queue_.transition(job.id, JobState::kInterrupted, "printer lost the job: " + err.message);
    return Step::kFinished;
  }
  const std::string message = status.message;
  switch (status.phase) {
    case JobPhase::kPending:
    case JobPhase::kHeld:
      return Step::kTracking;
    case JobPhase::kProcessing:
    case JobPhase::kStopped:
      if (job.state == JobState::kSent) queue_.transition(job.id, JobState::kPrinting, message);
      return Step::kTracking;
    case JobPhase::kCompleted:
      queue_.transition(job.id, JobState::kDone, message);
      return Step::kFinished;
    case JobPhase::kCanceled:
      queue_.transition(job.id, JobState::kCancelled, "cancelled at the printer");
      return Step::kFinished;
    case JobPhase::kAborted: {
      // The printer gave up: say why (its reasons tell staff what to fix).
      PrinterStatus printer;
      std::string why = message;
      if (!driver_.query(&printer) && printer.condition != PrinterCondition::kReady) {
        why = printer.staff_message;
        condition_ = printer.condition;
        staff_message_ = printer.staff_message;
      }
      queue_.transition(job.id, JobState::kFailed, why.empty() ? "aborted by printer" : why);
      return Step::kFinished;
    }
  }
  return Step::kTracking;
}

PrintSpooler::Step PrintSpooler::send(const Job& job) {
  PrinterStatus printer;
  DriverError err = driver_.query(&printer);
  if (err) {
    staff_message_ = "Printer not reachable: " + err.message;
    condition_ = PrinterCondition::kOffline;
    return Step::kWaitingForPrinter;
  }
  condition_ = printer.condition;
  staff_message_ = printer.staff_message;
  if (!printer.supports_3mf) {
    staff_message_ = "This printer does not accept 3MF models";
    return Step::kWaitingForPrinter;
  }
  if (printer.condition != PrinterCondition::kReady || !printer.accepting_jobs)
    return Step::kWaitingForPrinter;
  JobTicket ticket;  // the 3D job template keeps the kiosk's defaults (printer_driver.h)
  ticket.job_name = job.claim_code;
  ticket.document_path = job.model_path;
  ticket.toy_has_plinth = job.toy.plinth;  // its own base: no brim under it
  err = driver_.validate(ticket);
  if (err.code == DriverError::kNoPrinter || err.code == DriverError::kTransport ||
      err.code == DriverError::kNotReady) {
    staff_message_ = err.message;
    return Step::kWaitingForPrinter;
  }
  if (err) {
    queue_.transition(job.id, JobState::kFailed, "printer refused the job: " + err.message);
    return Step::kFinished;
  }
  if (QueueResult r = queue_.transition(job.id, JobState::kSending)) {
    staff_message_ = "queue: " + r.message;
    return Step::kError;
  }
  int printer_job_id = 0;
  err = driver_.submit(ticket, &printer_job_id);
  if (err) {
    auto now = queue_.get(job.id);
    if (now && now->cancel_requested) {  // staff cancelled it while it was being sent
      queue_.transition(job.id, JobState::kCancelled,
                        "cancelled by staff while sending (pending USB transfers cancelled)");
      staff_message_ = "job " + std::to_string(job.id) + " cancelled";
      return Step::kFinished;
    }
  }
  switch (err.code) {
    case DriverError::kOk:
      queue_.transition(job.id, JobState::kSent, "", printer_job_id);
      return Step::kSent;
    case DriverError::kNoPrinter:
    case DriverError::kNotReady:  // nothing reached the printer: try again later
      queue_.transition(job.id, JobState::kQueued, err.message);
      staff_message_ = err.message;
      return Step::kWaitingForPrinter;
    case DriverError::kTransport:  // part of it may be at the printer: staff decide
      queue_.transition(job.id, JobState::kInterrupted,
                        "connection lost while sending: check the printer, then reprint or "
                        "dismiss");
      staff_message_ = err.message;
      return Step::kFinished;
    default:
      queue_.transition(job.id, JobState::kFailed, err.message);
      return Step::kFinished;
  }
}

PrintSpooler::Step PrintSpooler::cancel_at_printer(const Job& job) {
  if (job.printer_job_id > 0) {
    DriverError err = driver_.cancel(job.printer_job_id);
    if (err.code == DriverError::kNoPrinter || err.code == DriverError::kTransport) {
      staff_message_ = "cancel waits for the printer: " + err.message;
      condition_ = PrinterCondition::kOffline;
      return Step::kWaitingForPrinter;  // the request stays; tried again next step
    }
    if (err) {  // refused: the job ended at the printer first; record how
      PrinterJobStatus status;
      if (!driver_.job_status(job.printer_job_id, &status) &&
          status.phase == JobPhase::kCompleted) {
        queue_.transition(job.id, JobState::kDone, "finished before the cancel reached it");
        return Step::kFinished;
      }
    }
  }
  queue_.transition(job.id, JobState::kCancelled, "cancelled by staff");
  staff_message_ = "job " + std::to_string(job.id) + " cancelled";
  return Step::kFinished;
}

bool PrintSpooler::abort_if_cancel_requested(const JobQueue& queue, PrinterDriver& driver) {
  auto job = queue.cancel_requested();
  if (!job || job->state != JobState::kSending) return false;
  driver.abort_exchange();
  return true;
}

QueueResult PrintSpooler::cancel(int64_t job_id) {
  auto job = queue_.get(job_id);
  if (!job) return {QueueResult::kNotFound, "no such job", job_id};
  if ((job->state == JobState::kSent || job->state == JobState::kPrinting) &&
      job->printer_job_id > 0) {
    DriverError err = driver_.cancel(job->printer_job_id);
    if (err && err.code != DriverError::kRefused)  // refused: already finished there
      return {QueueResult::kIo, "printer did not take the cancel: " + err.message, job_id};
  }
  return queue_.transition(job_id, JobState::kCancelled, "cancelled by staff");
}

}  // namespace cs::printer
