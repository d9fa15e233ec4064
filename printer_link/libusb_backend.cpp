// libusb 1.0 backend: enumeration and hotplug of IPP-USB interfaces and CDC-ACM serial ports
// (control + data interface pairs), claim with kernel driver auto-detach (usblp, cdc_acm),
// class requests on endpoint 0, bulk transfers with timeouts. Transfers are libusb's asynchronous
// ones, waited for in the calling thread (what libusb_bulk_transfer does inside), so that
// another thread can libusb_cancel_transfer them.
#include <libusb.h>

#include <algorithm>
#include <mutex>
#include <optional>
#include <set>

#include "printer_link/cdc_acm_port.h"
#include "printer_link/internal/builtin_backends.h"

namespace cs::printer {
namespace {

UsbStatus map_status(int rc) {
  switch (rc) {
    case LIBUSB_SUCCESS:
      return UsbStatus::kOk;
    case LIBUSB_ERROR_TIMEOUT:
      return UsbStatus::kTimeout;
    case LIBUSB_ERROR_PIPE:
      return UsbStatus::kStall;
    case LIBUSB_ERROR_NO_DEVICE:
      return UsbStatus::kNoDevice;
    case LIBUSB_ERROR_ACCESS:
      return UsbStatus::kAccess;
    case LIBUSB_ERROR_BUSY:
      return UsbStatus::kBusy;
    case LIBUSB_ERROR_NOT_FOUND:
      return UsbStatus::kNotFound;
    case LIBUSB_ERROR_INVALID_PARAM:
      return UsbStatus::kInvalid;
    default:
      return UsbStatus::kIo;
  }
}

// Converts libusb's parsed configuration into ours, so the same validator runs on it.
ConfigDescriptor convert(const libusb_config_descriptor& cfg) {
  ConfigDescriptor out;
  out.value = cfg.bConfigurationValue;
  out.declared_interfaces = cfg.bNumInterfaces;
  for (int i = 0; i < cfg.bNumInterfaces; ++i) {
    const libusb_interface& intf = cfg.interface[i];
    for (int a = 0; a < intf.num_altsetting; ++a) {
      const libusb_interface_descriptor& alt = intf.altsetting[a];
      InterfaceDescriptor d;
      d.number = alt.bInterfaceNumber;
      d.alt_setting = alt.bAlternateSetting;
      d.interface_class = alt.bInterfaceClass;
      d.interface_subclass = alt.bInterfaceSubClass;
      d.interface_protocol = alt.bInterfaceProtocol;
      d.declared_endpoints = alt.bNumEndpoints;
      for (int e = 0; e < alt.bNumEndpoints; ++e)
        d.endpoints.push_back({alt.endpoint[e].bEndpointAddress, alt.endpoint[e].bmAttributes,
                               alt.endpoint[e].wMaxPacketSize});
      out.interfaces.push_back(std::move(d));
    }
  }
  return out;
}

UsbStatus map_transfer_status(libusb_transfer_status status) {
  switch (status) {
    case LIBUSB_TRANSFER_COMPLETED:
      return UsbStatus::kOk;
    case LIBUSB_TRANSFER_TIMED_OUT:
      return UsbStatus::kTimeout;
    case LIBUSB_TRANSFER_CANCELLED:
      return UsbStatus::kCancelled;
    case LIBUSB_TRANSFER_STALL:
      return UsbStatus::kStall;
    case LIBUSB_TRANSFER_NO_DEVICE:
      return UsbStatus::kNoDevice;
    default:
      return UsbStatus::kIo;
  }
}

class LibusbDevice final : public UsbDevice {
 public:
  LibusbDevice(libusb_context* ctx, libusb_device_handle* handle, UsbDeviceId id)
      : ctx_(ctx), handle_(handle), id_(id) {}
  ~LibusbDevice() override {
    libusb_release_interface(handle_, id_.interface.number);
    if (id_.kind == UsbInterfaceKind::kCdcAcm)
      libusb_release_interface(handle_, id_.control_interface);
    libusb_close(handle_);  // the kernel driver is re-attached by auto-detach
  }
  const UsbDeviceId& id() const override { return id_; }
  UsbStatus control_out(uint8_t request_type, uint8_t request, uint16_t value, uint16_t index,
                        std::span<const uint8_t> data, std::chrono::milliseconds timeout) override {
    const int rc = libusb_control_transfer(
        handle_, request_type, request, value, index, const_cast<uint8_t*>(data.data()),
        static_cast<uint16_t>(data.size()), static_cast<unsigned>(timeout.count()));
    return rc < 0 ? map_status(rc) : UsbStatus::kOk;
  }
  UsbTransfer bulk_write(std::span<const uint8_t> data,
                         std::chrono::milliseconds timeout) override {
    return transfer(id_.interface.bulk_out, const_cast<uint8_t*>(data.data()), data.size(),
                    timeout);
  }
  UsbTransfer bulk_read(std::span<uint8_t> buffer, std::chrono::milliseconds timeout) override {
    return transfer(id_.interface.bulk_in, buffer.data(), buffer.size(), timeout);
  }
  UsbStatus clear_halt(uint8_t endpoint) override {
    // After LIBUSB_ERROR_PIPE: nothing may stay queued on the halted endpoint (another
    // thread's transfer on it is cancelled), then the halt is cleared on the device.
    cancel(endpoint);
    return map_status(libusb_clear_halt(handle_, endpoint));
  }
  void cancel_pending() override { cancel(0xff); }

 private:
  // Cancels the transfers in flight on `endpoint` (0xff: on all). They complete as
  // LIBUSB_TRANSFER_CANCELLED in the threads that wait for them.
  void cancel(uint8_t endpoint) {
    std::lock_guard lock(pending_mutex_);
    for (libusb_transfer* t : pending_)
      if (endpoint == 0xff || t->endpoint == endpoint) libusb_cancel_transfer(t);
  }

  static void LIBUSB_CALL on_transfer_done(libusb_transfer* t) {
    *static_cast<int*>(t->user_data) = 1;
  }

  UsbTransfer transfer(uint8_t endpoint, uint8_t* data, std::size_t size,
                       std::chrono::milliseconds timeout) {
    libusb_transfer* t = libusb_alloc_transfer(0);
    if (!t) return {UsbStatus::kIo, 0};
    int completed = 0;
    const int len = static_cast<int>(std::min<std::size_t>(size, 1 << 20));
    libusb_fill_bulk_transfer(t, handle_, endpoint, data, len, &LibusbDevice::on_transfer_done,
                              &completed, static_cast<unsigned>(timeout.count()));
    std::unique_lock lock(pending_mutex_);
    int rc = libusb_submit_transfer(t);
    if (rc != 0) {
      lock.unlock();
      libusb_free_transfer(t);
      return {map_status(rc), 0};
    }
    pending_.insert(t);
    lock.unlock();
    while (!completed) {
      rc = libusb_handle_events_completed(ctx_, &completed);
      if (rc < 0 && rc != LIBUSB_ERROR_INTERRUPTED) {
        // Event handling broke: cancel and wait for the cancellation to land, as
        // libusb_bulk_transfer does, so the transfer is never freed while in flight.
        libusb_cancel_transfer(t);
        while (!completed)
          if (libusb_handle_events_completed(ctx_, &completed) < 0) break;
        break;
      }
    }
    lock.lock();
    pending_.erase(t);
    lock.unlock();
    UsbTransfer result{map_transfer_status(t->status),
                       static_cast<std::size_t>(std::max(t->actual_length, 0))};
    if (!completed)
      result.status = UsbStatus::kIo;  // never freed while libusb may touch it
    else
      libusb_free_transfer(t);
    return result;
  }
  libusb_context* ctx_;
  libusb_device_handle* handle_;
  UsbDeviceId id_;
  std::mutex pending_mutex_;
  std::set<libusb_transfer*> pending_;
};

class LibusbBackend final : public UsbBackend {
 public:
  explicit LibusbBackend(libusb_context* ctx) : ctx_(ctx) {}
  ~LibusbBackend() override {
    if (hotplug_handle_) libusb_hotplug_deregister_callback(ctx_, hotplug_handle_);
    libusb_exit(ctx_);
  }

  std::vector<UsbDeviceId> enumerate() override {
    std::vector<UsbDeviceId> found;
    std::vector<std::string> rejected;
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    for (ssize_t i = 0; i < n; ++i) {
      UsbDeviceId id;
      if (describe(list[i], &id, &rejected)) found.push_back(id);
    }
    if (list) libusb_free_device_list(list, 1);
    std::lock_guard lock(mutex_);
    rejected_ = std::move(rejected);
    return found;
  }

  std::vector<std::string> rejected() const override {
    std::lock_guard lock(mutex_);
    return rejected_;
  }

  cs::Expected<std::unique_ptr<UsbDevice>, UsbStatus> open(const UsbDeviceId& id) override {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    libusb_device* match = nullptr;
    for (ssize_t i = 0; i < n; ++i)
      if (libusb_get_bus_number(list[i]) == id.bus &&
          libusb_get_device_address(list[i]) == id.address)
        match = list[i];
    std::unique_ptr<UsbDevice> result;
    UsbStatus status = UsbStatus::kNotFound;
    libusb_device_handle* handle = nullptr;
    if (match) {
      int rc = libusb_open(match, &handle);
      if (rc == 0) {
        // Auto-detach: usblp (or any kernel driver) is detached on claim, re-attached on release.
        libusb_set_auto_detach_kernel_driver(handle, 1);
        int current = 0;
        rc = libusb_get_configuration(handle, &current);
        if (rc == 0 && current != id.interface.config_value)
          rc = libusb_set_configuration(handle, id.interface.config_value);
        // A serial port's communications interface takes the class requests
        // (SET_LINE_CODING, SET_CONTROL_LINE_STATE) and must be claimed too, or cdc_acm
        // stays bound to it and would fight over the line state.
        bool control_claimed = false;
        if (rc == 0 && id.kind == UsbInterfaceKind::kCdcAcm) {
          rc = libusb_claim_interface(handle, id.control_interface);
          control_claimed = rc == 0;
        }
        if (rc == 0) rc = libusb_claim_interface(handle, id.interface.number);
        if (rc != 0 && control_claimed) libusb_release_interface(handle, id.control_interface);
        if (rc == 0 && id.interface.alt_setting != 0)
          rc = libusb_set_interface_alt_setting(handle, id.interface.number,
                                                id.interface.alt_setting);
        if (rc == 0) {
          result = std::make_unique<LibusbDevice>(ctx_, handle, id);
          handle = nullptr;
        }
      }
      status = map_status(rc);
    }
    if (handle) libusb_close(handle);
    if (list) libusb_free_device_list(list, 1);
    if (!result) return cs::Unexpected(status);
    return result;
  }

  bool set_hotplug_callback(HotplugCallback callback) override {
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) return false;
    callback_ = std::move(callback);
    if (hotplug_handle_) return true;
    const int rc = libusb_hotplug_register_callback(
        ctx_,
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                                          LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        LIBUSB_HOTPLUG_NO_FLAGS, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        LIBUSB_HOTPLUG_MATCH_ANY, &LibusbBackend::on_hotplug, this, &hotplug_handle_);
    return rc == LIBUSB_SUCCESS;
  }

  void handle_events(std::chrono::milliseconds timeout) override {
    timeval tv{static_cast<time_t>(timeout.count() / 1000),
               static_cast<suseconds_t>((timeout.count() % 1000) * 1000)};
    libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
  }

 private:
  // Checks the class-specific (functional) descriptors of a CDC communications interface:
  // each well formed, and a Union descriptor, if there is one, naming this control interface
  // as master and `data_interface` among its subordinates. The error is what is wrong.
  static cs::Expected<void, std::string> check_cdc_functional(const libusb_config_descriptor& cfg,
                                                              uint8_t control,
                                                              uint8_t data_interface) {
    for (int i = 0; i < cfg.bNumInterfaces; ++i) {
      const libusb_interface& intf = cfg.interface[i];
      if (intf.num_altsetting < 1 || intf.altsetting[0].bInterfaceNumber != control) continue;
      const libusb_interface_descriptor& alt = intf.altsetting[0];
      const unsigned char* p = alt.extra;
      int left = alt.extra_length;
      while (left > 0) {
        const int len = p[0];
        if (len < 2 || len > left)
          return cs::Unexpected("interface " + std::to_string(control) +
                                ": truncated class-specific descriptor (bLength " +
                                std::to_string(len) + ")");
        constexpr uint8_t kCsInterface = 0x24, kUnion = 0x06;
        if (p[1] == kCsInterface && len >= 3 && p[2] == kUnion) {
          if (len < 5 || p[3] != control)
            return cs::Unexpected("interface " + std::to_string(control) +
                                  ": Union descriptor does not name it");
          if (std::find(p + 4, p + len, data_interface) == p + len)
            return cs::Unexpected("interface " + std::to_string(control) +
                                  ": Union descriptor does not include data interface " +
                                  std::to_string(data_interface));
        }
        p += len;
        left -= len;
      }
      return {};
    }
    return cs::Unexpected("interface " + std::to_string(control) + ": not in the configuration");
  }

  // Fills `id` if the device has a valid IPP-USB interface, or else a valid CDC-ACM pair.
  static bool describe(libusb_device* dev, UsbDeviceId* id, std::vector<std::string>* rejected) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(dev, &dd) != 0) return false;
    id->bus = libusb_get_bus_number(dev);
    id->address = libusb_get_device_address(dev);
    id->vendor = dd.idVendor;
    id->product = dd.idProduct;
    if (dd.bLength != LIBUSB_DT_DEVICE_SIZE || dd.bDescriptorType != LIBUSB_DT_DEVICE) {
      rejected->push_back(id->describe() + ": bad device descriptor");
      return false;
    }
    for (uint8_t c = 0; c < dd.bNumConfigurations; ++c) {
      libusb_config_descriptor* cfg = nullptr;
      const int rc = libusb_get_config_descriptor(dev, c, &cfg);
      if (rc != 0) {
        rejected->push_back(id->describe() + ": unreadable configuration descriptor (" +
                            libusb_error_name(rc) + ")");
        continue;
      }
      std::vector<std::string> why;
      const ConfigDescriptor config = convert(*cfg);
      auto found = find_ipp_usb_interfaces(config, &why);
      if (!found.empty()) {
        libusb_free_config_descriptor(cfg);
        for (auto& w : why) rejected->push_back(id->describe() + ": " + w);
        id->interface = found.front();
        return true;
      }
      std::optional<CdcAcmInterface> port;
      for (const CdcAcmInterface& p : find_cdc_acm_interfaces(config, &why)) {
        const auto checked = check_cdc_functional(*cfg, p.control_interface, p.data_interface);
        if (checked) {
          port = p;
          break;
        }
        why.push_back(checked.error());
      }
      libusb_free_config_descriptor(cfg);
      for (auto& w : why) rejected->push_back(id->describe() + ": " + w);
      if (port) {
        set_cdc_acm_port(*port, id);
        return true;
      }
    }
    return false;
  }

  static int LIBUSB_CALL on_hotplug(libusb_context*, libusb_device* dev, libusb_hotplug_event event,
                                    void* self_ptr) {
    auto* self = static_cast<LibusbBackend*>(self_ptr);
    UsbDeviceId id;
    std::vector<std::string> rejected;
    if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED) {
      if (describe(dev, &id, &rejected) && self->callback_)
        self->callback_(HotplugEvent::kArrived, id);
    } else {
      // Descriptors may be gone already; report the bus position, callers match on it.
      id.bus = libusb_get_bus_number(dev);
      id.address = libusb_get_device_address(dev);
      if (self->callback_) self->callback_(HotplugEvent::kLeft, id);
    }
    return 0;  // stay registered
  }

  libusb_context* ctx_;
  mutable std::mutex mutex_;
  std::vector<std::string> rejected_;
  HotplugCallback callback_;
  libusb_hotplug_callback_handle hotplug_handle_ = 0;
};

}  // namespace

std::unique_ptr<UsbBackend> make_libusb_backend(const std::string& /*options*/) {
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) return nullptr;
  return std::make_unique<LibusbBackend>(ctx);
}

}  // namespace cs::printer
