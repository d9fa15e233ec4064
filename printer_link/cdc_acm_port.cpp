#include "printer_link/cdc_acm_port.h"

#include <optional>

namespace cs::printer {
namespace {

struct DataInterface {
  uint8_t number = 0;
  uint8_t bulk_in = 0, bulk_out = 0;
  uint16_t max_in = 0, max_out = 0;
};

bool valid_bulk_size(uint16_t size) {
  return size == 8 || size == 16 || size == 32 || size == 64 || size == 512;
}

}  // namespace

IppUsbInterface CdcAcmInterface::bulk_pair() const {
  IppUsbInterface pair;
  pair.config_value = config_value;
  pair.number = data_interface;
  pair.alt_setting = 0;
  pair.bulk_in = bulk_in;
  pair.bulk_out = bulk_out;
  pair.max_packet_in = max_packet_in;
  pair.max_packet_out = max_packet_out;
  return pair;
}

std::vector<CdcAcmInterface> find_cdc_acm_interfaces(const ConfigDescriptor& config,
                                                     std::vector<std::string>* rejected) {
  auto reject = [&](const InterfaceDescriptor& intf, const std::string& why) {
    if (rejected) rejected->push_back("interface " + std::to_string(intf.number) + ": " + why);
  };
  std::vector<std::pair<uint8_t, uint8_t>> controls;  // (number, notify endpoint)
  std::vector<DataInterface> datas;
  for (const InterfaceDescriptor& intf : config.interfaces) {
    if (intf.alt_setting != 0) continue;
    if (intf.interface_class == 0x02 && intf.interface_subclass == 0x02) {
      uint8_t notify = 0;
      for (const EndpointDescriptor& ep : intf.endpoints)
        if ((ep.attributes & 3) == 3 && (ep.address & 0x80)) notify = ep.address;
      controls.push_back({intf.number, notify});
    } else if (intf.interface_class == 0x0A) {
      DataInterface d;
      d.number = intf.number;
      int ins = 0, outs = 0;
      bool bad = false;
      for (const EndpointDescriptor& ep : intf.endpoints) {
        if ((ep.attributes & 3) != 2) continue;
        const uint16_t size = ep.max_packet & 0x7ff;
        if ((ep.address & 0x0f) == 0 || (ep.address & 0x70) != 0 || !valid_bulk_size(size)) {
          reject(intf,
                 "bulk endpoint with invalid address or wMaxPacketSize " + std::to_string(size));
          bad = true;
          break;
        }
        if (ep.address & 0x80) {
          ++ins;
          d.bulk_in = ep.address;
          d.max_in = size;
        } else {
          ++outs;
          d.bulk_out = ep.address;
          d.max_out = size;
        }
      }
      if (bad) continue;
      if (ins != 1 || outs != 1) {
        reject(intf, "CDC data interface needs one bulk IN and one bulk OUT, has " +
                         std::to_string(ins) + " IN and " + std::to_string(outs) + " OUT");
        continue;
      }
      datas.push_back(d);
    }
  }
  std::vector<CdcAcmInterface> found;
  for (const auto& [control, notify] : controls) {
    std::optional<DataInterface> data;
    for (const DataInterface& d : datas)
      if (d.number == control + 1) data = d;
    if (!data && controls.size() == 1 && datas.size() == 1) data = datas.front();
    if (!data) {
      if (rejected)
        rejected->push_back("interface " + std::to_string(control) +
                            ": CDC control interface without a data interface");
      continue;
    }
    CdcAcmInterface port;
    port.config_value = config.value;
    port.control_interface = control;
    port.data_interface = data->number;
    port.bulk_in = data->bulk_in;
    port.bulk_out = data->bulk_out;
    port.notify_in = notify;
    port.max_packet_in = data->max_in;
    port.max_packet_out = data->max_out;
    found.push_back(port);
  }
  return found;
}

void set_cdc_acm_port(const CdcAcmInterface& port, UsbDeviceId* id) {
  id->interface = port.bulk_pair();
  id->kind = UsbInterfaceKind::kCdcAcm;
  id->control_interface = port.control_interface;
}

CdcAcmInterface cdc_acm_port_of(const UsbDeviceId& id) {
  CdcAcmInterface port;
  port.config_value = id.interface.config_value;
  port.data_interface = id.interface.number;
  port.control_interface =
      id.kind == UsbInterfaceKind::kCdcAcm
          ? id.control_interface
          : static_cast<uint8_t>(id.interface.number > 0 ? id.interface.number - 1 : 0);
  port.bulk_in = id.interface.bulk_in;
  port.bulk_out = id.interface.bulk_out;
  port.max_packet_in = id.interface.max_packet_in;
  port.max_packet_out = id.interface.max_packet_out;
  return port;
}

std::array<uint8_t, 7> encode_line_coding(const LineCoding& c) {
  return {static_cast<uint8_t>(c.baud & 0xff),
          static_cast<uint8_t>((c.baud >> 8) & 0xff),
          static_cast<uint8_t>((c.baud >> 16) & 0xff),
          static_cast<uint8_t>((c.baud >> 24) & 0xff),
          c.stop_bits,
          c.parity,
          c.data_bits};
}

cs::Expected<void, UsbStatus> configure_cdc_acm(UsbDevice& device, const CdcAcmInterface& port,
                                                const LineCoding& coding,
                                                std::chrono::milliseconds timeout) {
  const auto bytes = encode_line_coding(coding);
  UsbStatus s = device.control_out(kCdcRequestType, kCdcSetLineCoding, 0, port.control_interface,
                                   bytes, timeout);
  if (s != UsbStatus::kOk) return cs::Unexpected(s);
  constexpr uint16_t kDtr = 1, kRts = 2;
  s = device.control_out(kCdcRequestType, kCdcSetControlLineState, kDtr | kRts,
                         port.control_interface, {}, timeout);
  if (s != UsbStatus::kOk) return cs::Unexpected(s);
  return {};
}

std::vector<uint8_t> cdc_acm_config_descriptor(uint16_t max_packet) {
  const uint8_t lo = max_packet & 0xff, hi = max_packet >> 8;
  std::vector<uint8_t> d = {
      9, 2,    0,    0,    2,  1,    0,  0x80, 50,  // configuration, 2 interfaces, value 1
      9, 4,    0,    0,    1,  2,    2,  1,    0,   // interface 0: CDC control, ACM, AT commands
      5, 0x24, 0,    0x10, 1,                       // header functional descriptor, CDC 1.10
      5, 0x24, 1,    0,    1,                       // call management: data on interface 1
      4, 0x24, 2,    2,                             // ACM: line coding + serial state
      5, 0x24, 6,    0,    1,                       // union: control 0, subordinate 1
      7, 5,    0x83, 3,    8,  0,    16,            // interrupt IN 0x83 (notifications)
      9, 4,    1,    0,    2,  0x0A, 0,  0,    0,   // interface 1: CDC data
      7, 5,    0x81, 2,    lo, hi,   0,             // bulk IN 0x81
      7, 5,    0x02, 2,    lo, hi,   0,             // bulk OUT 0x02
  };
  d[2] = static_cast<uint8_t>(d.size());
  return d;
}

}  // namespace cs::printer
