#include "printer_link/filament_driver.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

namespace cs::printer {
namespace {

bool matches(const std::string& usb_id, const UsbDeviceId& device) {
  if (usb_id.empty()) return true;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04x:%04x", device.vendor, device.product);
  if (usb_id == buf) return true;
  return usb_id == std::string(buf) + ":" + device.serial;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

class SerialFilamentDriver final : public FilamentDriver {
 public:
  SerialFilamentDriver(std::shared_ptr<UsbBackend> backend, FilamentDriverOptions options)
      : backend_(std::move(backend)), options_(std::move(options)) {}

  ~SerialFilamentDriver() override {
    std::lock_guard lock(mutex_);
    for (auto& [id, job] : jobs_) {
      job->streamer.cancel();
      if (job->thread.joinable()) job->thread.join();
    }
  }

  cs::Expected<PrinterStatus, DriverError> query() override {
    PrinterStatus status;
    std::lock_guard lock(mutex_);
    if (active_locked()) {
      status.state = 4;
      status.condition = PrinterCondition::kBusy;
      status.staff_message = "printing";
      status.accepting_jobs = false;
      status.supports_3mf = true;
      return status;
    }
    if (!find_locked()) return driver_error(DriverErrc::kNoPrinter, "no USB serial printer found");
    status.state = 3;
    status.condition = PrinterCondition::kReady;
    status.accepting_jobs = true;
    // The spooler's gate for "takes the kiosk's print document": here the sliced G-code.
    status.supports_3mf = true;
    status.make_and_model = "Marlin (USB serial)";
    return status;
  }

  cs::Expected<void, DriverError> validate(const JobTicket& ticket) override {
    if (ends_with(ticket.document_path, ".3mf"))
      return driver_error(DriverErrc::kUnsupported,
                          "a serial printer needs sliced G-code, not a 3MF");
    const auto program = load_gcode_file(ticket.document_path);
    if (!program) return driver_error(DriverErrc::kFile, program.error());
    if (program->commands.empty())
      return driver_error(DriverErrc::kUnsupported, "the G-code file has no commands");
    return {};
  }

  cs::Expected<int, DriverError> submit(const JobTicket& ticket) override {
    auto program = load_gcode_file(ticket.document_path);
    if (!program) return driver_error(DriverErrc::kFile, program.error());
    std::unique_lock lock(mutex_);
    if (active_locked())
      return driver_error(DriverErrc::kNotReady, "the printer is busy with a job");
    auto id = find_locked();
    if (!id) return driver_error(DriverErrc::kNoPrinter, "no USB serial printer found");
    auto opened = backend_->open(*id);
    if (!opened)
      return driver_error(DriverErrc::kNoPrinter,
                          std::string("cannot open printer: ") + to_string(opened.error()));
    std::unique_ptr<UsbDevice> device = std::move(opened).value();
    // The id's interface is the CDC data interface and control_interface the one that takes
    // the class requests. Backends without class requests (the fake) answer kInvalid, which
    // is not an error here.
    const CdcAcmInterface port = cdc_acm_port_of(*id);
    const auto coded = configure_cdc_acm(*device, port, options_.line_coding);
    if (!coded && coded.error() != UsbStatus::kInvalid)  // kInvalid: no class requests
      return driver_error(DriverErrc::kNoPrinter,
                          std::string("cannot set line coding: ") + to_string(coded.error()));
    auto job = std::make_unique<Job>(options_.stream);
    job->device = std::move(device);
    job->program = std::move(*program);
    Job* raw = job.get();
    raw->thread = std::thread([raw] { raw->streamer.run(*raw->device, raw->program); });
    const int new_id = ++last_id_;
    jobs_[new_id] = std::move(job);
    lock.unlock();

    // Wait for the handshake, so that "no printer" leaves the job queued.
    for (;;) {
      const StreamProgress p = raw->streamer.progress();
      if (p.state == StreamState::kNoPrinter) {
        raw->thread.join();
        std::lock_guard relock(mutex_);
        jobs_.erase(new_id);
        return driver_error(DriverErrc::kNoPrinter, p.message);
      }
      if (p.state != StreamState::kHandshake) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return new_id;
  }

  cs::Expected<PrinterJobStatus, DriverError> job_status(int job_id) override {
    auto p = progress(job_id);
    if (!p) return driver_error(DriverErrc::kRefused, "no such job at this printer");
    PrinterJobStatus status;
    status.job_id = job_id;
    status.message = std::to_string(p->acked_lines) + "/" + std::to_string(p->total_lines) +
                     " lines" + (p->message.empty() ? "" : ": " + p->message);
    switch (p->state) {
      case StreamState::kHandshake:
      case StreamState::kStreaming:
      case StreamState::kCancelling:
        status.phase = JobPhase::kProcessing;
        return status;
      case StreamState::kPaused:
        status.phase = JobPhase::kStopped;
        return status;
      case StreamState::kDone:
        status.phase = JobPhase::kCompleted;
        return status;
      case StreamState::kCancelled:
        status.phase = JobPhase::kCanceled;
        return status;
      case StreamState::kFailed:
        status.phase = JobPhase::kAborted;
        return status;
      case StreamState::kInterrupted:
      case StreamState::kNoPrinter:
        return driver_error(DriverErrc::kRefused, p->message);
    }
    return status;
  }

  cs::Expected<void, DriverError> cancel(int job_id) override {
    Job* job = find_job(job_id);
    if (!job) return driver_error(DriverErrc::kRefused, "no such job at this printer");
    if (stream_state_final(job->streamer.progress().state))
      return driver_error(DriverErrc::kRefused, "the job has already ended");
    job->streamer.cancel();
    const auto deadline = std::chrono::steady_clock::now() + options_.cancel_wait;
    while (!stream_state_final(job->streamer.progress().state)) {
      if (std::chrono::steady_clock::now() > deadline)
        return driver_error(DriverErrc::kTransport, "the printer did not take the cancel sequence");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const StreamProgress p = job->streamer.progress();
    if (p.state == StreamState::kCancelled) return {};
    return driver_error(DriverErrc::kTransport,
                        "cancel ended as " + std::string(to_string(p.state)) + ": " + p.message);
  }

  cs::Expected<void, DriverError> pause(int job_id) override {
    Job* job = find_job(job_id);
    if (!job || stream_state_final(job->streamer.progress().state))
      return driver_error(DriverErrc::kRefused, "no running job with this id");
    job->streamer.pause();
    return {};
  }

  cs::Expected<void, DriverError> resume(int job_id) override {
    Job* job = find_job(job_id);
    if (!job || stream_state_final(job->streamer.progress().state))
      return driver_error(DriverErrc::kRefused, "no running job with this id");
    job->streamer.resume();
    return {};
  }

  std::optional<StreamProgress> progress(int job_id) const override {
    std::lock_guard lock(mutex_);
    auto it = jobs_.find(job_id);
    if (it == jobs_.end()) return std::nullopt;
    return it->second->streamer.progress();
  }

 private:
  struct Job {
    explicit Job(const MarlinStreamOptions& options) : streamer(options) {}
    ~Job() {
      if (thread.joinable()) thread.join();
    }
    MarlinStreamer streamer;
    std::unique_ptr<UsbDevice> device;
    GcodeProgram program;
    std::thread thread;
  };

  bool active_locked() const {
    for (const auto& [id, job] : jobs_)
      if (!stream_state_final(job->streamer.progress().state)) return true;
    return false;
  }
  // A CDC-ACM port first; a bare bulk pair (the fake's IPP-style descriptors) otherwise.
  std::optional<UsbDeviceId> find_locked() const {
    std::optional<UsbDeviceId> bulk_only;
    for (const UsbDeviceId& d : backend_->enumerate()) {
      if (!matches(options_.usb_id, d)) continue;
      if (d.kind == UsbInterfaceKind::kCdcAcm) return d;
      if (!bulk_only) bulk_only = d;
    }
    return bulk_only;
  }
  Job* find_job(int job_id) {
    std::lock_guard lock(mutex_);
    auto it = jobs_.find(job_id);
    return it == jobs_.end() ? nullptr : it->second.get();
  }

  std::shared_ptr<UsbBackend> backend_;
  FilamentDriverOptions options_;
  mutable std::mutex mutex_;
  std::map<int, std::unique_ptr<Job>> jobs_;
  int last_id_ = 0;
};

}  // namespace

std::unique_ptr<FilamentDriver> make_filament_driver(std::shared_ptr<UsbBackend> backend,
                                                     FilamentDriverOptions options) {
  return std::make_unique<SerialFilamentDriver>(std::move(backend), std::move(options));
}

}  // namespace cs::printer
