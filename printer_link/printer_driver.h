// Printer drivers: what the job spooler needs from a printer, independent of the protocol.
// The IPP driver (PWG 5100.21 3D printing, model/3mf documents) runs over an IppTransport:
// the USB bridge (UsbPrinterPort) on the kiosk, or plain TCP for tests.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "printer_link/usb_backend.h"
#include "printer_link/usb_http_bridge.h"

namespace cs::printer {

// What a staff member has to do about the printer, from its printer-state-reasons.
enum class PrinterCondition {
  kReady,
  kBusy,           // printing something else
  kOutOfMaterial,  // media-empty, marker-supply-empty, material-empty, ...
  kDoorOpen,       // door-open, cover-open, interlock-open
  kJammed,         // media-jam, extruder-jam, ...
  kOffline,        // offline, paused, shutdown, not reachable
  kError,          // another *-error reason
};
const char* to_string(PrinterCondition condition);

struct PrinterStatus {
  int state = 0;  // IPP printer-state: 3 idle, 4 processing, 5 stopped
  std::vector<std::string> reasons;
  std::string state_message;
  std::string make_and_model;
  bool accepting_jobs = false;
  bool supports_3mf = false;
  PrinterCondition condition = PrinterCondition::kOffline;
  std::string staff_message;  // one line for the staff screen
};

// Maps printer-state and printer-state-reasons to a condition and a staff message.
PrinterCondition classify_printer(int state, const std::vector<std::string>& reasons,
                                  std::string* staff_message);

enum class JobPhase { kPending, kHeld, kProcessing, kStopped, kCanceled, kAborted, kCompleted };
const char* to_string(JobPhase phase);

struct PrinterJobStatus {
  int job_id = 0;
  JobPhase phase = JobPhase::kPending;
  std::vector<std::string> reasons;
  std::string message;
};

struct DriverError {
  enum Code {
    kOk,
    kNoPrinter,    // nothing to talk to (unplugged, not found): nothing was sent
    kTransport,    // the connection broke during an exchange: the printer may have data
    kUnsupported,  // the printer does not take model/3mf
    kNotReady,     // stopped or not accepting jobs (see the condition)
    kRefused,      // the printer answered with an IPP error status
    kFile,         // the model file could not be read
  };
  Code code = kOk;
  std::string message;
  int ipp_status = 0;
  explicit operator bool() const { return code != kOk; }
};

struct JobTicket {
  std::string job_name;       // claim code, never the child's name
  std::string document_path;  // the creature.3mf
  std::string user = "creatureshop";
};

class PrinterDriver {
 public:
  virtual ~PrinterDriver() = default;
  virtual DriverError query(PrinterStatus* status) = 0;
  // Holds / continues a job at the printer; the queue keeps it `printing` meanwhile and
  // job_status reports kStopped. Drivers that cannot pause say kUnsupported.
  virtual DriverError pause(int /*job_id*/) {
    return {DriverError::kUnsupported, "this printer cannot pause", 0};
  }
  virtual DriverError resume(int /*job_id*/) {
    return {DriverError::kUnsupported, "this printer cannot resume", 0};
  }
  virtual DriverError validate(const JobTicket& ticket) = 0;
  virtual DriverError submit(const JobTicket& ticket, int* job_id) = 0;
  virtual DriverError job_status(int job_id, PrinterJobStatus* status) = 0;
  virtual DriverError cancel(int job_id) = 0;
};

// Where libcups connects: a host name or an AF_UNIX socket path ("/..."), and a port.
struct IppTarget {
  std::string host;
  int port = 0;
  std::string resource = "/ipp/print";
};

class IppTransport {
 public:
  virtual ~IppTransport() = default;
  // Makes the target available (for USB: finds, opens and bridges the printer).
  virtual DriverError acquire(IppTarget* target) = 0;
  // The last exchange failed: a USB port checks whether the device is gone and drops it.
  virtual void exchange_failed() = 0;
  // After a failed exchange: could any byte of it have reached the printer? Transports that
  // cannot tell say yes, so that a job is never assumed unsent when it may have been sent.
  virtual bool last_exchange_reached_printer() const { return true; }
};

class TcpIppTransport final : public IppTransport {
 public:
  TcpIppTransport(std::string host, int port) : target_{std::move(host), port, "/ipp/print"} {}
  DriverError acquire(IppTarget* target) override {
    *target = target_;
    return {};
  }
  void exchange_failed() override {}

 private:
  IppTarget target_;
};

// IPP-over-USB: discovers the printer through a UsbBackend, claims it, bridges it to a socket
// in `socket_dir`; after NO_DEVICE it closes everything and rediscovers on the next acquire.
class UsbPrinterPort final : public IppTransport {
 public:
  // `usb_id`: empty (first IPP-USB printer), "VVVV:PPPP" or "VVVV:PPPP:SERIAL".
  UsbPrinterPort(std::shared_ptr<UsbBackend> backend, std::string socket_dir,
                 std::string usb_id = {}, UsbHttpBridge::Options options = {});
  ~UsbPrinterPort() override;
  DriverError acquire(IppTarget* target) override;
  void exchange_failed() override;
  bool last_exchange_reached_printer() const override { return last_reached_; }
  bool connected() const { return bridge_ != nullptr; }
  int reconnects() const { return opens_; }
  const UsbHttpBridge* bridge() const { return bridge_.get(); }

 private:
  bool matches(const UsbDeviceId& device) const;
  std::shared_ptr<UsbBackend> backend_;
  std::string socket_dir_, usb_id_;
  UsbHttpBridge::Options options_;
  std::unique_ptr<UsbHttpBridge> bridge_;
  int opens_ = 0;
  bool last_reached_ = true;
};

struct IppDriverOptions {
  std::chrono::milliseconds io_timeout{15000};  // libcups gives up on a silent printer
};
std::unique_ptr<PrinterDriver> make_ipp_driver(std::shared_ptr<IppTransport> transport,
                                               IppDriverOptions options = {});

// SHA-256 of a file as 64 lowercase hex digits (libcups cupsHashData); empty on error.
std::string sha256_file(const std::string& path);

}  // namespace cs::printer
