#include "printer_link/usb_backend.h"

#include <cstdio>
#include <map>
#include <mutex>

#include "printer_link/internal/builtin_backends.h"

namespace cs::printer {

const char* to_string(UsbStatus status) {
  switch (status) {
    case UsbStatus::kOk:
      return "ok";
    case UsbStatus::kTimeout:
      return "timeout";
    case UsbStatus::kStall:
      return "endpoint stalled";
    case UsbStatus::kNoDevice:
      return "device unplugged";
    case UsbStatus::kAccess:
      return "permission denied";
    case UsbStatus::kBusy:
      return "interface busy";
    case UsbStatus::kNotFound:
      return "device not found";
    case UsbStatus::kInvalid:
      return "invalid descriptor or argument";
    case UsbStatus::kIo:
      return "I/O error";
    case UsbStatus::kCancelled:
      return "transfer cancelled";
  }
  return "unknown";
}

namespace {
constexpr uint8_t kDtConfig = 2, kDtInterface = 4, kDtEndpoint = 5;

std::string at(std::size_t offset, const std::string& what) {
  return "config descriptor offset " + std::to_string(offset) + ": " + what;
}
}  // namespace

cs::Expected<ConfigDescriptor, std::string> parse_config_descriptor(std::span<const uint8_t> raw) {
  ConfigDescriptor out;
  auto fail = [](std::string why) { return cs::Unexpected(std::move(why)); };
  if (raw.size() < 9) return fail(at(0, "shorter than a configuration descriptor"));
  if (raw[0] != 9 || raw[1] != kDtConfig) return fail(at(0, "not a configuration descriptor"));
  const std::size_t total = raw[2] | (raw[3] << 8);
  if (total < 9 || total > raw.size())
    return fail(at(2, "wTotalLength " + std::to_string(total) + " does not fit the " +
                          std::to_string(raw.size()) + " bytes read"));
  out.declared_interfaces = raw[4];
  out.value = raw[5];
  InterfaceDescriptor* current = nullptr;
  std::size_t pos = 9;
  while (pos < total) {
    if (total - pos < 2) return fail(at(pos, "truncated descriptor header"));
    const uint8_t length = raw[pos], type = raw[pos + 1];
    if (length < 2) return fail(at(pos, "bLength " + std::to_string(length) + " < 2"));
    if (pos + length > total) return fail(at(pos, "descriptor runs past wTotalLength"));
    if (type == kDtInterface) {
      if (length < 9) return fail(at(pos, "interface descriptor too short"));
      if (current && current->endpoints.size() != current->declared_endpoints)
        return fail(at(pos, "previous interface declared " +
                                std::to_string(current->declared_endpoints) + " endpoints, has " +
                                std::to_string(current->endpoints.size())));
      InterfaceDescriptor intf;
      intf.number = raw[pos + 2];
      intf.alt_setting = raw[pos + 3];
      intf.declared_endpoints = raw[pos + 4];
      intf.interface_class = raw[pos + 5];
      intf.interface_subclass = raw[pos + 6];
      intf.interface_protocol = raw[pos + 7];
      if (intf.declared_endpoints > 30) return fail(at(pos, "more than 30 endpoints declared"));
      out.interfaces.push_back(intf);
      current = &out.interfaces.back();
    } else if (type == kDtEndpoint) {
      if (length < 7) return fail(at(pos, "endpoint descriptor too short"));
      if (!current) return fail(at(pos, "endpoint before any interface"));
      if (current->endpoints.size() >= current->declared_endpoints)
        return fail(at(pos, "more endpoints than bNumEndpoints"));
      EndpointDescriptor ep;
      ep.address = raw[pos + 2];
      ep.attributes = raw[pos + 3];
      ep.max_packet = static_cast<uint16_t>(raw[pos + 4] | (raw[pos + 5] << 8));
      current->endpoints.push_back(ep);
    } else if (type == kDtConfig) {
      return fail(at(pos, "nested configuration descriptor"));
    }  // class-specific and other descriptors are skipped by length
    pos += length;
  }
  if (current && current->endpoints.size() != current->declared_endpoints)
    return fail(at(pos, "last interface is missing endpoints"));
  if (out.interfaces.empty()) return fail(at(9, "no interface descriptors"));
  return out;
}

std::vector<IppUsbInterface> find_ipp_usb_interfaces(const ConfigDescriptor& config,
                                                     std::vector<std::string>* rejected) {
  std::vector<IppUsbInterface> found;
  auto reject = [&](const InterfaceDescriptor& intf, const std::string& why) {
    if (rejected)
      rejected->push_back("interface " + std::to_string(intf.number) + " alt " +
                          std::to_string(intf.alt_setting) + ": " + why);
  };
  for (const InterfaceDescriptor& intf : config.interfaces) {
    if (intf.interface_class != 7 || intf.interface_subclass != 1 || intf.interface_protocol != 4)
      continue;
    if (config.declared_interfaces != 0 && intf.number >= config.declared_interfaces) {
      reject(intf, "interface number beyond bNumInterfaces");
      continue;
    }
    IppUsbInterface ipp;
    ipp.config_value = config.value;
    ipp.number = intf.number;
    ipp.alt_setting = intf.alt_setting;
    int ins = 0, outs = 0;
    bool bad = false;
    for (const EndpointDescriptor& ep : intf.endpoints) {
      if ((ep.attributes & 3) != 2) continue;  // IPP-USB also allows an interrupt endpoint
      const uint16_t size = ep.max_packet & 0x7ff;
      if ((ep.address & 0x0f) == 0 || (ep.address & 0x70) != 0) {
        reject(intf, "bulk endpoint with invalid address");
        bad = true;
        break;
      }
      if (size != 8 && size != 16 && size != 32 && size != 64 && size != 512 && size != 1024) {
        reject(intf, "bulk endpoint with wMaxPacketSize " + std::to_string(size));
        bad = true;
        break;
      }
      if (ep.address & 0x80) {
        ++ins;
        ipp.bulk_in = ep.address;
        ipp.max_packet_in = size;
      } else {
        ++outs;
        ipp.bulk_out = ep.address;
        ipp.max_packet_out = size;
      }
    }
    if (bad) continue;
    if (ins != 1 || outs != 1) {
      reject(intf, "needs exactly one bulk IN and one bulk OUT endpoint, has " +
                       std::to_string(ins) + " IN and " + std::to_string(outs) + " OUT");
      continue;
    }
    found.push_back(ipp);
  }
  return found;
}

const char* to_string(UsbInterfaceKind kind) {
  return kind == UsbInterfaceKind::kCdcAcm ? "cdc-acm" : "ipp-usb";
}

std::string UsbDeviceId::describe() const {
  char buf[96];
  if (kind == UsbInterfaceKind::kCdcAcm)
    std::snprintf(buf, sizeof buf, "bus %u addr %u (%04x:%04x) if %u+%u (cdc-acm)", bus, address,
                  vendor, product, control_interface, interface.number);
  else
    std::snprintf(buf, sizeof buf, "bus %u addr %u (%04x:%04x) if %u", bus, address, vendor,
                  product, interface.number);
  return buf;
}

namespace {
struct Registry {
  std::mutex mutex;
  std::map<std::string, UsbBackendFactory> factories;
  Registry() { factories["libusb"] = make_libusb_backend; }
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

bool register_usb_backend(const std::string& name, UsbBackendFactory factory) {
  std::lock_guard lock(registry().mutex);
  return registry().factories.emplace(name, std::move(factory)).second;
}

cs::Expected<std::unique_ptr<UsbBackend>, std::string> create_usb_backend(
    const std::string& name, const std::string& options) {
  UsbBackendFactory factory;
  {
    std::lock_guard lock(registry().mutex);
    auto it = registry().factories.find(name);
    if (it != registry().factories.end()) factory = it->second;
  }
  std::unique_ptr<UsbBackend> backend = factory ? factory(options) : nullptr;
  if (!backend) return cs::Unexpected("no USB backend " + name);
  return backend;
}

std::vector<std::string> usb_backend_names() {
  std::lock_guard lock(registry().mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : registry().factories) names.push_back(name);
  return names;
}

UsbTransfer write_all(UsbDevice& device, std::span<const uint8_t> data,
                      std::chrono::milliseconds timeout, std::chrono::milliseconds deadline,
                      int max_stalls) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  UsbTransfer total;
  int stalls = 0;
  while (total.transferred < data.size()) {
    UsbTransfer t = device.bulk_write(data.subspan(total.transferred), timeout);
    total.transferred += t.transferred;  // counts also on timeout and stall
    if (t.status == UsbStatus::kOk) continue;
    if (t.status == UsbStatus::kTimeout) {
      if (std::chrono::steady_clock::now() >= end) {
        total.status = UsbStatus::kTimeout;
        return total;
      }
      continue;
    }
    if (t.status == UsbStatus::kStall && stalls++ < max_stalls) {
      const UsbStatus cleared = device.clear_halt(device.id().interface.bulk_out);
      if (cleared == UsbStatus::kOk) continue;
      total.status = cleared;
      return total;
    }
    total.status = t.status;
    return total;
  }
  return total;
}

}  // namespace cs::printer
