// Printer drivers: what the job spooler needs from a printer, independent of the protocol.
// The IPP driver (PWG 5100.21 3D printing, model/3mf documents) runs over an IppTransport:
// the USB bridge (UsbPrinterPort) on the kiosk, or plain TCP for tests.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/expected.h"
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

// PWG 5100.21 (IPP 3D Printing Extensions): a material the printer knows (materials-col).
struct PrintMaterial {
  std::string key, name, color, type;            // material-key, -name, -color, -type
  int min_temperature = 0, max_temperature = 0;  // material-temperature, degrees Celsius
};

// What a PWG 5100.21 printer says about itself; empty for a printer without 3D attributes.
struct Printer3dCapabilities {
  std::vector<std::string> job_creation_attributes;  // job-creation-attributes-supported
  std::vector<std::string> material_members;         // materials-col-supported
  std::vector<PrintMaterial> materials_ready;        // materials-col-ready: loaded now
  std::vector<int> print_quality_supported;          // 3 draft, 4 normal, 5 high
  bool platform_heated = false;                      // platform-temperature-supported given
  int platform_min_c = 0, platform_max_c = 0;
  std::vector<std::string> print_base_supported, print_supports_supported;
  int volume_x_mm = 0, volume_y_mm = 0, volume_z_mm = 0;  // printer-volume-supported
  bool accepts(const std::string& job_attribute) const;
};

struct PrinterStatus {
  int state = 0;  // IPP printer-state: 3 idle, 4 processing, 5 stopped
  std::vector<std::string> reasons;
  std::string state_message;
  std::string make_and_model;
  bool accepting_jobs = false;
  bool supports_3mf = false;
  Printer3dCapabilities three_d;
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

// Why a driver (or transport) call failed; success is the Expected's value.
enum class DriverErrc {
  kNoPrinter,    // nothing to talk to (unplugged, not found): nothing was sent
  kTransport,    // the connection broke during an exchange: the printer may have data
  kUnsupported,  // the printer does not take model/3mf
  kNotReady,     // stopped or not accepting jobs (see the condition)
  kRefused,      // the printer answered with an IPP error status
  kFile,         // the model file could not be read
};
using DriverError = cs::Error<DriverErrc>;
// `return driver_error(code, message);` from a function returning any Expected<T, DriverError>.
inline cs::Unexpected<DriverError> driver_error(DriverErrc code, std::string message) {
  return cs::Unexpected(DriverError{code, std::move(message)});
}

struct JobTicket {
  std::string job_name;       // claim code, never the child's name
  std::string document_path;  // the creature.3mf
  std::string user = "creatureshop";
  // PWG 5100.21 job template. Each is sent only when the printer lists it in
  // job-creation-attributes-supported and supports the value; 0 or "" leaves it out.
  int print_quality = 4;            // normal
  std::string print_base = "brim";  // a small figure stands better on a brim
  // The toy stands on a plinth of its own (report.json print.base.plinth): print-base is then
  // `none`, whatever print_base says (a brim or raft under a plinth only has to be cut off).
  bool toy_has_plinth = false;
  std::string print_supports = "standard";  // arms, ears and tails overhang
  std::string material_key;                 // "": the first of materials-col-ready
  int platform_temperature_c = 0;           // 0: the printer's default
};

class PrinterDriver {
 public:
  virtual ~PrinterDriver() = default;
  virtual cs::Expected<PrinterStatus, DriverError> query() = 0;
  // Holds / continues a job at the printer; the queue keeps it `printing` meanwhile and
  // job_status reports kStopped. Drivers that cannot pause say kUnsupported.
  virtual cs::Expected<void, DriverError> pause(int /*job_id*/) {
    return driver_error(DriverErrc::kUnsupported, "this printer cannot pause");
  }
  virtual cs::Expected<void, DriverError> resume(int /*job_id*/) {
    return driver_error(DriverErrc::kUnsupported, "this printer cannot resume");
  }
  virtual cs::Expected<void, DriverError> validate(const JobTicket& ticket) = 0;
  // The printer's job id (> 0).
  virtual cs::Expected<int, DriverError> submit(const JobTicket& ticket) = 0;
  virtual cs::Expected<PrinterJobStatus, DriverError> job_status(int job_id) = 0;
  virtual cs::Expected<void, DriverError> cancel(int job_id) = 0;
  // From another thread: abandons the exchange in progress (a Print-Job being sent), which
  // then fails with kTransport; on USB the pending transfers are cancelled. The default is
  // for drivers whose exchanges are short enough to wait for.
  virtual void abort_exchange() {}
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
  virtual cs::Expected<IppTarget, DriverError> acquire() = 0;
  // The last exchange failed: a USB port checks whether the device is gone and drops it.
  virtual void exchange_failed() = 0;
  // After a failed exchange: could any byte of it have reached the printer? Transports that
  // cannot tell say yes, so that a job is never assumed unsent when it may have been sent.
  virtual bool last_exchange_reached_printer() const { return true; }
  // From any thread: abandons the exchange in progress (USB: cancels pending transfers).
  virtual void abort() {}
};

class TcpIppTransport final : public IppTransport {
 public:
  TcpIppTransport(std::string host, int port) : target_{std::move(host), port, "/ipp/print"} {}
  cs::Expected<IppTarget, DriverError> acquire() override { return target_; }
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
  cs::Expected<IppTarget, DriverError> acquire() override;
  void exchange_failed() override;
  bool last_exchange_reached_printer() const override { return last_reached_; }
  void abort() override;
  bool connected() const { return bridge_ != nullptr; }
  int reconnects() const { return opens_; }
  const UsbHttpBridge* bridge() const { return bridge_.get(); }

 private:
  bool matches(const UsbDeviceId& device) const;
  std::shared_ptr<UsbBackend> backend_;
  std::string socket_dir_, usb_id_;
  UsbHttpBridge::Options options_;
  std::mutex bridge_mutex_;  // abort() comes from another thread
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
