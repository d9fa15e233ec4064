// IPP driver over libcups: libcups encodes and decodes IPP (ippWriteIO/ippReadIO inside
// cupsDoIORequest) and speaks HTTP over whatever socket the transport provides.
#include <cups/cups.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>

#include "printer_link/printer_driver.h"

namespace cs::printer {

const char* to_string(PrinterCondition condition) {
  switch (condition) {
    case PrinterCondition::kReady:
      return "ready";
    case PrinterCondition::kBusy:
      return "busy";
    case PrinterCondition::kOutOfMaterial:
      return "out of material";
    case PrinterCondition::kDoorOpen:
      return "door open";
    case PrinterCondition::kJammed:
      return "jammed";
    case PrinterCondition::kOffline:
      return "offline";
    case PrinterCondition::kError:
      return "error";
  }
  return "unknown";
}

const char* to_string(JobPhase phase) {
  switch (phase) {
    case JobPhase::kPending:
      return "pending";
    case JobPhase::kHeld:
      return "held";
    case JobPhase::kProcessing:
      return "processing";
    case JobPhase::kStopped:
      return "stopped";
    case JobPhase::kCanceled:
      return "canceled";
    case JobPhase::kAborted:
      return "aborted";
    case JobPhase::kCompleted:
      return "completed";
  }
  return "unknown";
}

namespace {
// "media-empty-error" -> "media-empty". The severity suffix does not change what staff must
// do (ippeveprinter itself reports media-empty as -warning while printing and -report when
// idle); it only decides whether an unknown reason counts as an error.
std::string base_reason(const std::string& reason, std::string* severity) {
  for (const char* suffix : {"-error", "-warning", "-report"}) {
    const std::size_t n = std::strlen(suffix);
    if (reason.size() > n && reason.compare(reason.size() - n, n, suffix) == 0) {
      *severity = suffix + 1;
      return reason.substr(0, reason.size() - n);
    }
  }
  *severity = "";
  return reason;
}

}  // namespace

PrinterCondition classify_printer(int state, const std::vector<std::string>& reasons,
                                  std::string* staff_message) {
  struct Rule {
    const char* reason;
    PrinterCondition condition;
    const char* message;
  };
  // First match wins, most actionable first. PWG 5100.21 adds the material-* and extruder-*
  // reasons for 3D printers; PWG 5100.9 the media and marker ones.
  static const Rule kRules[] = {
      {"material-empty", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"material-needed", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"media-empty", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"media-needed", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"marker-supply-empty", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"toner-empty", PrinterCondition::kOutOfMaterial, "Out of material: load filament"},
      {"door-open", PrinterCondition::kDoorOpen, "Printer door is open: close it"},
      {"cover-open", PrinterCondition::kDoorOpen, "Printer cover is open: close it"},
      {"interlock-open", PrinterCondition::kDoorOpen, "Printer door is open: close it"},
      {"media-jam", PrinterCondition::kJammed, "Material jam: clear the feeder"},
      {"extruder-jam", PrinterCondition::kJammed, "Extruder jam: clear the nozzle"},
      {"offline", PrinterCondition::kOffline, "Printer is offline: check power and cable"},
      {"shutdown", PrinterCondition::kOffline, "Printer is shutting down"},
      {"paused", PrinterCondition::kOffline, "Printer is paused: resume it on its panel"},
      {"moving-to-paused", PrinterCondition::kOffline, "Printer is pausing"},
      {"timed-out", PrinterCondition::kOffline, "Printer does not answer: check the cable"},
  };
  std::string fallback;
  for (const std::string& reason : reasons) {
    std::string severity;
    const std::string base = base_reason(reason, &severity);
    if (base == "none") continue;
    for (const Rule& rule : kRules) {
      if (base == rule.reason) {
        if (staff_message) *staff_message = rule.message;
        return rule.condition;
      }
    }
    if (severity == "error" && fallback.empty()) fallback = base;
  }
  if (!fallback.empty() || state == IPP_PSTATE_STOPPED) {
    if (staff_message)
      *staff_message =
          "Printer stopped: " + (fallback.empty() ? std::string("unknown reason") : fallback);
    return PrinterCondition::kError;
  }
  if (state == IPP_PSTATE_PROCESSING) {
    if (staff_message) *staff_message = "Printer is busy printing";
    return PrinterCondition::kBusy;
  }
  if (state == IPP_PSTATE_IDLE) {
    if (staff_message) *staff_message = "Printer ready";
    return PrinterCondition::kReady;
  }
  if (staff_message) *staff_message = "Printer state unknown";
  return PrinterCondition::kOffline;
}

std::string sha256_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return {};
  unsigned char hash[32];
  if (cupsHashData("sha2-256", data.data(), data.size(), hash, sizeof hash) != 32) return {};
  char hex[65];
  for (int i = 0; i < 32; ++i) std::snprintf(hex + 2 * i, 3, "%02x", hash[i]);
  return std::string(hex, 64);
}

namespace {

std::vector<std::string> strings_of(ipp_t* response, const char* name) {
  std::vector<std::string> out;
  ipp_attribute_t* attr = ippFindAttribute(response, name, IPP_TAG_ZERO);
  for (int i = 0; attr && i < ippGetCount(attr); ++i)
    if (const char* s = ippGetString(attr, i, nullptr)) out.emplace_back(s);
  return out;
}

std::string string_of(ipp_t* collection, const char* name) {
  auto v = strings_of(collection, name);
  return v.empty() ? std::string() : v.front();
}

int integer_of(ipp_t* collection, const char* name) {
  ipp_attribute_t* attr = ippFindAttribute(collection, name, IPP_TAG_ZERO);
  return attr ? ippGetInteger(attr, 0) : 0;
}

std::vector<PrintMaterial> materials_of(ipp_t* response, const char* name) {
  std::vector<PrintMaterial> out;
  ipp_attribute_t* attr = ippFindAttribute(response, name, IPP_TAG_BEGIN_COLLECTION);
  for (int i = 0; attr && i < ippGetCount(attr); ++i) {
    ipp_t* col = ippGetCollection(attr, i);
    if (!col) continue;
    PrintMaterial m{string_of(col, "material-key"),
                    string_of(col, "material-name"),
                    string_of(col, "material-color"),
                    string_of(col, "material-type"),
                    0,
                    0};
    if (ipp_attribute_t* t = ippFindAttribute(col, "material-temperature", IPP_TAG_RANGE))
      m.min_temperature = ippGetRange(t, 0, &m.max_temperature);
    if (!m.key.empty()) out.push_back(std::move(m));
  }
  return out;
}

// The PWG 5100.21 printer description attributes of a Get-Printer-Attributes response.
Printer3dCapabilities parse_3d_capabilities(ipp_t* response) {
  Printer3dCapabilities c;
  c.job_creation_attributes = strings_of(response, "job-creation-attributes-supported");
  c.material_members = strings_of(response, "materials-col-supported");
  c.materials_ready = materials_of(response, "materials-col-ready");
  if (ipp_attribute_t* q = ippFindAttribute(response, "print-quality-supported", IPP_TAG_ENUM))
    for (int i = 0; i < ippGetCount(q); ++i)
      c.print_quality_supported.push_back(ippGetInteger(q, i));
  if (ipp_attribute_t* t =
          ippFindAttribute(response, "platform-temperature-supported", IPP_TAG_RANGE)) {
    c.platform_heated = true;
    c.platform_min_c = ippGetRange(t, 0, &c.platform_max_c);
  }
  c.print_base_supported = strings_of(response, "print-base-supported");
  c.print_supports_supported = strings_of(response, "print-supports-supported");
  if (ipp_attribute_t* v =
          ippFindAttribute(response, "printer-volume-supported", IPP_TAG_BEGIN_COLLECTION)) {
    ipp_t* col = ippGetCollection(v, 0);
    c.volume_x_mm = integer_of(col, "x-dimension");
    c.volume_y_mm = integer_of(col, "y-dimension");
    c.volume_z_mm = integer_of(col, "z-dimension");
  }
  return c;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

const std::string kNoBase = "none";  // print-base for a toy on its own plinth

// IPP job-state to the phase; nullopt when missing or unknown.
std::optional<JobPhase> job_phase_of(int job_state) {
  switch (job_state) {
    case IPP_JSTATE_PENDING:
      return JobPhase::kPending;
    case IPP_JSTATE_HELD:
      return JobPhase::kHeld;
    case IPP_JSTATE_PROCESSING:
      return JobPhase::kProcessing;
    case IPP_JSTATE_STOPPED:
      return JobPhase::kStopped;
    case IPP_JSTATE_CANCELED:
      return JobPhase::kCanceled;
    case IPP_JSTATE_ABORTED:
      return JobPhase::kAborted;
    case IPP_JSTATE_COMPLETED:
      return JobPhase::kCompleted;
    default:
      return std::nullopt;
  }
}

class IppDriver final : public PrinterDriver {
 public:
  IppDriver(std::shared_ptr<IppTransport> transport, IppDriverOptions options)
      : transport_(std::move(transport)), options_(options) {}

  cs::Expected<PrinterStatus, DriverError> query() override {
    static const char* const kAttrs[] = {
        "printer-state", "printer-state-reasons", "printer-state-message",
        "document-format-supported", "printer-is-accepting-jobs", "printer-make-and-model",
        // PWG 5100.21
        "job-creation-attributes-supported", "materials-col-supported", "materials-col-ready",
        "print-quality-supported", "platform-temperature-supported", "print-base-supported",
        "print-supports-supported", "printer-volume-supported"};
    ipp_t* request = ippNewRequest(IPP_OP_GET_PRINTER_ATTRIBUTES);
    ippAddStrings(request, IPP_TAG_OPERATION, IPP_TAG_KEYWORD, "requested-attributes",
                  static_cast<int>(std::size(kAttrs)), nullptr, kAttrs);
    auto reply = exchange(request, -1);
    if (!reply) return cs::Unexpected(reply.error());
    ipp_t* response = *reply;
    PrinterStatus status;
    status.state = ippGetInteger(ippFindAttribute(response, "printer-state", IPP_TAG_ENUM), 0);
    status.reasons = strings_of(response, "printer-state-reasons");
    auto msg = strings_of(response, "printer-state-message");
    if (!msg.empty()) status.state_message = msg.front();
    auto model = strings_of(response, "printer-make-and-model");
    if (!model.empty()) status.make_and_model = model.front();
    status.accepting_jobs =
        ippGetBoolean(ippFindAttribute(response, "printer-is-accepting-jobs", IPP_TAG_BOOLEAN), 0);
    auto formats = strings_of(response, "document-format-supported");
    status.supports_3mf = std::find(formats.begin(), formats.end(), "model/3mf") != formats.end();
    status.condition = classify_printer(status.state, status.reasons, &status.staff_message);
    status.three_d = parse_3d_capabilities(response);
    capabilities_ = status.three_d;
    ippDelete(response);
    return status;
  }

  cs::Expected<void, DriverError> validate(const JobTicket& ticket) override {
    ipp_t* request = ippNewRequest(IPP_OP_VALIDATE_JOB);
    add_job_attributes(request, ticket);
    auto reply = exchange(request, -1, &ticket);
    if (!reply) return cs::Unexpected(reply.error());
    ippDelete(*reply);
    return {};
  }

  cs::Expected<int, DriverError> submit(const JobTicket& ticket) override {
    const int fd = ::open(ticket.document_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return driver_error(DriverErrc::kFile, "cannot open the model file");
    ipp_t* request = ippNewRequest(IPP_OP_PRINT_JOB);
    add_job_attributes(request, ticket);
    ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_NAME, "document-name", nullptr,
                 "creature.3mf");
    auto reply = exchange(request, fd, &ticket);
    ::close(fd);
    if (!reply) return cs::Unexpected(reply.error());
    const int job_id = ippGetInteger(ippFindAttribute(*reply, "job-id", IPP_TAG_INTEGER), 0);
    ippDelete(*reply);
    if (job_id <= 0)
      return driver_error(DriverErrc::kRefused, "Print-Job response without a job-id");
    return job_id;
  }

  cs::Expected<PrinterJobStatus, DriverError> job_status(int job_id) override {
    static const char* const kAttrs[] = {"job-state", "job-state-reasons", "job-state-message"};
    ipp_t* request = ippNewRequest(IPP_OP_GET_JOB_ATTRIBUTES);
    ippAddInteger(request, IPP_TAG_OPERATION, IPP_TAG_INTEGER, "job-id", job_id);
    ippAddStrings(request, IPP_TAG_OPERATION, IPP_TAG_KEYWORD, "requested-attributes",
                  static_cast<int>(std::size(kAttrs)), nullptr, kAttrs);
    auto reply = exchange(request, -1);
    if (!reply) return cs::Unexpected(reply.error());
    ipp_t* response = *reply;
    const std::optional<JobPhase> phase =
        job_phase_of(ippGetInteger(ippFindAttribute(response, "job-state", IPP_TAG_ENUM), 0));
    PrinterJobStatus status;
    status.job_id = job_id;
    status.phase = phase.value_or(JobPhase::kPending);
    status.reasons = strings_of(response, "job-state-reasons");
    auto msg = strings_of(response, "job-state-message");
    if (!msg.empty()) status.message = msg.front();
    ippDelete(response);
    if (!phase) return driver_error(DriverErrc::kRefused, "job-state missing or unknown");
    return status;
  }

  void abort_exchange() override { transport_->abort(); }

  cs::Expected<void, DriverError> cancel(int job_id) override {
    ipp_t* request = ippNewRequest(IPP_OP_CANCEL_JOB);
    ippAddInteger(request, IPP_TAG_OPERATION, IPP_TAG_INTEGER, "job-id", job_id);
    auto reply = exchange(request, -1);
    if (!reply) return cs::Unexpected(reply.error());
    ippDelete(*reply);
    return {};
  }

 private:
  void add_job_attributes(ipp_t* request, const JobTicket& ticket) {
    ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_NAME, "job-name", nullptr,
                 ticket.job_name.c_str());
    ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_MIMETYPE, "document-format", nullptr,
                 "model/3mf");
    user_ = ticket.user;
  }

  // PWG 5100.21 job template, as far as the printer (last query) takes each attribute. The
  // job group goes after every operation attribute (IPP requires the groups in order).
  void add_job_template(ipp_t* request, const JobTicket& ticket) {
    const Printer3dCapabilities& c = capabilities_;
    const auto& q = c.print_quality_supported;
    if (ticket.print_quality > 0 && c.accepts("print-quality") &&
        std::find(q.begin(), q.end(), ticket.print_quality) != q.end())
      ippAddInteger(request, IPP_TAG_JOB, IPP_TAG_ENUM, "print-quality", ticket.print_quality);
    const std::string& base = ticket.toy_has_plinth ? kNoBase : ticket.print_base;
    if (!base.empty() && c.accepts("print-base") && contains(c.print_base_supported, base))
      ippAddString(request, IPP_TAG_JOB, IPP_TAG_KEYWORD, "print-base", nullptr, base.c_str());
    if (!ticket.print_supports.empty() && c.accepts("print-supports") &&
        contains(c.print_supports_supported, ticket.print_supports))
      ippAddString(request, IPP_TAG_JOB, IPP_TAG_KEYWORD, "print-supports", nullptr,
                   ticket.print_supports.c_str());
    if (ticket.platform_temperature_c > 0 && c.accepts("platform-temperature") &&
        c.platform_heated && ticket.platform_temperature_c >= c.platform_min_c &&
        ticket.platform_temperature_c <= c.platform_max_c)
      ippAddInteger(request, IPP_TAG_JOB, IPP_TAG_INTEGER, "platform-temperature",
                    ticket.platform_temperature_c);
    if (c.accepts("materials-col") && !c.materials_ready.empty()) {
      const PrintMaterial* m = &c.materials_ready.front();
      for (const auto& ready : c.materials_ready)
        if (ready.key == ticket.material_key) m = &ready;
      // Only the members the printer lists in materials-col-supported (material-key always).
      auto member = [&](const char* name) { return contains(c.material_members, name); };
      ipp_t* col = ippNew();
      ippAddString(col, IPP_TAG_ZERO, IPP_TAG_KEYWORD, "material-key", nullptr, m->key.c_str());
      if (member("material-name") && !m->name.empty())
        ippAddString(col, IPP_TAG_ZERO, IPP_TAG_NAME, "material-name", nullptr, m->name.c_str());
      if (member("material-color") && !m->color.empty())
        ippAddString(col, IPP_TAG_ZERO, IPP_TAG_KEYWORD, "material-color", nullptr,
                     m->color.c_str());
      if (member("material-type") && !m->type.empty())
        ippAddString(col, IPP_TAG_ZERO, IPP_TAG_KEYWORD, "material-type", nullptr, m->type.c_str());
      ippAddCollection(request, IPP_TAG_JOB, "materials-col", col);
      ippDelete(col);
    }
  }

  static int on_timeout(http_t*, void*) { return 0; }  // 0: give up instead of waiting more

  // Adds printer-uri and the user, connects, sends, and reads the response. Consumes
  // `request`. The response (never null) must be ippDelete'd.
  cs::Expected<ipp_t*, DriverError> exchange(ipp_t* request, int infile,
                                             const JobTicket* job_template = nullptr) {
    auto acquired = transport_->acquire();
    if (!acquired) {
      ippDelete(request);
      return cs::Unexpected(acquired.error());
    }
    const IppTarget& target = *acquired;
    const bool local = !target.host.empty() && target.host.front() == '/';
    char uri[1024];
    httpAssembleURI(HTTP_URI_CODING_ALL, uri, sizeof uri, "ipp", nullptr,
                    local ? "localhost" : target.host.c_str(), local ? 0 : target.port,
                    target.resource.c_str());
    ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_URI, "printer-uri", nullptr, uri);
    ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_NAME, "requesting-user-name", nullptr,
                 user_.c_str());
    if (job_template) add_job_template(request, *job_template);
    http_t* http =
        httpConnect2(target.host.c_str(), target.port, nullptr, AF_UNSPEC, HTTP_ENCRYPTION_NEVER, 1,
                     static_cast<int>(options_.io_timeout.count()), nullptr);
    if (!http) {
      ippDelete(request);
      transport_->exchange_failed();
      return driver_error(DriverErrc::kNoPrinter,
                          std::string("cannot connect: ") + cupsLastErrorString());
    }
    httpSetTimeout(http, static_cast<double>(options_.io_timeout.count()) / 1000.0, on_timeout,
                   nullptr);
    // cupsDoIORequest frees the request and writes it with ippWriteIO, reads with ippReadIO.
    ipp_t* reply = cupsDoIORequest(http, request, target.resource.c_str(), infile, -1);
    httpClose(http);
    if (!reply) {
      transport_->exchange_failed();
      const bool reached = transport_->last_exchange_reached_printer();
      return driver_error(
          reached ? DriverErrc::kTransport : DriverErrc::kNoPrinter,
          std::string(reached ? "no IPP response" : "printer gone before the request") + ": " +
              cupsLastErrorString());
    }
    const int status = ippGetStatusCode(reply);
    if (status >= IPP_STATUS_ERROR_BAD_REQUEST) {
      const char* text = ippErrorString(static_cast<ipp_status_t>(status));
      const DriverErrc code =
          status == IPP_STATUS_ERROR_BUSY || status == IPP_STATUS_ERROR_NOT_ACCEPTING_JOBS
              ? DriverErrc::kNotReady
          : status == IPP_STATUS_ERROR_DOCUMENT_FORMAT_NOT_SUPPORTED ? DriverErrc::kUnsupported
                                                                     : DriverErrc::kRefused;
      std::string message = std::string("printer refused: ") + text;
      ippDelete(reply);
      return driver_error(code, std::move(message));
    }
    return reply;
  }

  std::shared_ptr<IppTransport> transport_;
  IppDriverOptions options_;
  std::string user_ = "creatureshop";
  Printer3dCapabilities capabilities_;  // from the last query
};

}  // namespace

bool Printer3dCapabilities::accepts(const std::string& job_attribute) const {
  return contains(job_creation_attributes, job_attribute);
}

std::unique_ptr<PrinterDriver> make_ipp_driver(std::shared_ptr<IppTransport> transport,
                                               IppDriverOptions options) {
  return std::make_unique<IppDriver>(std::move(transport), options);
}

// ---- UsbPrinterPort

UsbPrinterPort::UsbPrinterPort(std::shared_ptr<UsbBackend> backend, std::string socket_dir,
                               std::string usb_id, UsbHttpBridge::Options options)
    : backend_(std::move(backend)),
      socket_dir_(std::move(socket_dir)),
      usb_id_(std::move(usb_id)),
      options_(options) {}

UsbPrinterPort::~UsbPrinterPort() = default;

bool UsbPrinterPort::matches(const UsbDeviceId& device) const {
  if (usb_id_.empty()) return true;
  std::string id = usb_id_;  // the VVVV:PPPP part is hex: compare it case-insensitively
  for (std::size_t i = 0; i < id.size() && i < 9; ++i)
    id[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(id[i])));
  char want[64];
  std::snprintf(want, sizeof want, "%04x:%04x", device.vendor, device.product);
  if (id.size() == 9) return id == want;
  return id == std::string(want) + ":" + device.serial;
}

cs::Expected<IppTarget, DriverError> UsbPrinterPort::acquire() {
  std::lock_guard lock(bridge_mutex_);
  if (bridge_ && bridge_->failure() != UsbStatus::kOk) bridge_.reset();
  if (!bridge_) {
    if (!backend_) return driver_error(DriverErrc::kNoPrinter, "no USB backend");
    std::vector<UsbDeviceId> found = backend_->enumerate();
    auto it = std::find_if(found.begin(), found.end(), [&](const UsbDeviceId& id) {
      return id.kind == UsbInterfaceKind::kIppUsb && matches(id);
    });
    if (it == found.end()) {
      std::string why = "no IPP-over-USB printer found";
      auto rejected = backend_->rejected();
      if (!rejected.empty()) why += " (refused: " + rejected.front() + ")";
      return driver_error(DriverErrc::kNoPrinter, why);
    }
    auto device = backend_->open(*it);
    if (!device)
      return driver_error(DriverErrc::kNoPrinter,
                          "cannot claim " + it->describe() + ": " + to_string(device.error()));
    const std::string path = socket_dir_ + "/ipp-usb.sock";
    auto bridge = UsbHttpBridge::start(std::move(device).value(), path, options_);
    if (!bridge) return driver_error(DriverErrc::kNoPrinter, "bridge: " + bridge.error());
    bridge_ = std::move(bridge).value();
    ++opens_;
  }
  return IppTarget{bridge_->socket_path(), 0, "/ipp/print"};
}

void UsbPrinterPort::exchange_failed() {
  // Whatever broke (NO_DEVICE, a fatal stall or timeout, a half-sent request), the HTTP
  // stream on the bulk endpoints is no longer in a known place: close the device; the next
  // acquire rediscovers and claims it afresh.
  std::lock_guard lock(bridge_mutex_);
  last_reached_ = bridge_ == nullptr || bridge_->connection_bytes_to_device() > 0;
  bridge_.reset();
}

void UsbPrinterPort::abort() {
  std::lock_guard lock(bridge_mutex_);
  if (bridge_) bridge_->cancel();
}

}  // namespace cs::printer
