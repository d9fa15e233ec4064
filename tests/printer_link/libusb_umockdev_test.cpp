// The libusb backend against an emulated printer-class USB device, and an emulated CDC-ACM
// Marlin board (umockdev). The test plays the kernel's usbfs: it answers the ioctls libusb
// issues (claim, submit/reap bulk and control URBs, clear halt), so enumeration, hotplug,
// claim, class requests, bulk transfers, timeouts, stalls and unplug go through libusb's real
// Linux code path. Runs under umockdev-wrapper (LD_PRELOAD).
#include <gtest/gtest.h>
#include <linux/ioctl.h>
#include <linux/usbdevice_fs.h>
#include <umockdev.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "printer_link/cdc_acm_port.h"
#include "printer_link/marlin_protocol.h"
#include "printer_link/marlin_streamer.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "printer_link/usb_backend.h"

using namespace cs::printer;
using namespace std::chrono_literals;

namespace {

std::string hex(const std::vector<uint8_t>& bytes) {
  std::string out;
  char b[3];
  for (uint8_t v : bytes) {
    std::snprintf(b, sizeof b, "%02x", v);
    out += b;
  }
  return out;
}

std::vector<uint8_t> device_descriptor() {
  return {18, 1, 0x00, 0x02, 0, 0, 0, 64, 0x50, 0x1d, 0x3d, 0x3d, 0x00, 0x01, 1, 2, 3, 1};
}

// A Prusa Research board (2c99:0002, Original Prusa i3 MK3): device class 2 (communications),
// one configuration with the CDC-ACM pair of cdc_acm_config_descriptor().
std::vector<uint8_t> prusa_device_descriptor() {
  return {18, 1, 0x00, 0x02, 2, 0, 0, 64, 0x99, 0x2c, 0x02, 0x00, 0x00, 0x01, 1, 2, 3, 1};
}

// One control request as the device saw it: the 8-byte setup packet and the data stage.
struct ControlRequest {
  uint8_t request_type = 0, request = 0;
  uint16_t value = 0, index = 0;
  std::vector<uint8_t> data;
};

// The emulated device: what the host wrote to bulk OUT, what it will answer on bulk IN.
struct EmulatedPrinter {
  std::mutex mutex;
  std::vector<uint8_t> received;
  std::deque<uint8_t> to_host;
  std::deque<UMockdevIoctlData*> done;         // URBs ready to reap
  std::vector<UMockdevIoctlData*> pending_in;  // IN URBs waiting for data
  bool stall_next_out = false;
  bool gone = false;
  bool marlin = false;  // answer "ok" to every line received on bulk OUT, like Marlin
  std::vector<ControlRequest> control;
  std::vector<unsigned> claimed, released;  // interface numbers, in order
  std::atomic<int> claims{0}, clear_halts{0}, discards{0};

  ~EmulatedPrinter() {
    for (auto* d : done) umockdev_ioctl_data_unref(d);
    for (auto* d : pending_in) umockdev_ioctl_data_unref(d);
  }

  // Moves data into waiting IN URBs (called with the mutex held).
  void fill_pending() {
    while (!pending_in.empty() && !to_host.empty()) {
      UMockdevIoctlData* urb_data = pending_in.front();
      pending_in.erase(pending_in.begin());
      auto* urb = reinterpret_cast<usbdevfs_urb*>(urb_data->data);
      const int n = std::min<int>(urb->buffer_length, static_cast<int>(to_host.size()));
      auto* buf = static_cast<uint8_t*>(urb->buffer);
      for (int i = 0; i < n; ++i) {
        buf[i] = to_host.front();
        to_host.pop_front();
      }
      urb->actual_length = n;
      urb->status = 0;
      done.push_back(urb_data);
    }
  }
};

gboolean handle_ioctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer user) {
  auto* dev = static_cast<EmulatedPrinter*>(user);
  const gulong request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  std::lock_guard lock(dev->mutex);
  switch (request) {
    case USBDEVFS_GET_CAPABILITIES: {
      UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(guint32), nullptr);
      *reinterpret_cast<guint32*>(d->data) =
          USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM |
          USBDEVFS_CAP_REAP_AFTER_DISCONNECT | USBDEVFS_CAP_ZERO_PACKET;
      umockdev_ioctl_data_unref(d);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_CLAIMINTERFACE:
    case USBDEVFS_DISCONNECT_CLAIM: {
      // Both start with the interface number (unsigned int).
      UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(unsigned), nullptr);
      dev->claimed.push_back(*reinterpret_cast<unsigned*>(d->data));
      umockdev_ioctl_data_unref(d);
      ++dev->claims;
      umockdev_ioctl_client_complete(client, dev->gone ? -1 : 0, dev->gone ? ENODEV : 0);
      return TRUE;
    }
    case USBDEVFS_RELEASEINTERFACE: {
      UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(unsigned), nullptr);
      dev->released.push_back(*reinterpret_cast<unsigned*>(d->data));
      umockdev_ioctl_data_unref(d);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_RESET:
    case USBDEVFS_IOCTL:  // reconnect of the kernel driver after release (auto-detach)
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    case USBDEVFS_GETDRIVER:  // no kernel driver bound
      umockdev_ioctl_client_complete(client, -1, ENODATA);
      return TRUE;
    case USBDEVFS_CLEAR_HALT:
      ++dev->clear_halts;
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    case USBDEVFS_SUBMITURB: {
      if (dev->gone) {
        umockdev_ioctl_client_complete(client, -1, ENODEV);
        return TRUE;
      }
      UMockdevIoctlData* urb_data =
          umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
      auto* urb = reinterpret_cast<usbdevfs_urb*>(urb_data->data);
      UMockdevIoctlData* buf = umockdev_ioctl_data_resolve(
          urb_data, G_STRUCT_OFFSET(usbdevfs_urb, buffer), urb->buffer_length, nullptr);
      if (urb->type == USBDEVFS_URB_TYPE_CONTROL && urb->buffer_length >= 8) {
        // libusb puts the setup packet in front of the data stage.
        const auto* p = static_cast<const uint8_t*>(buf->data);
        ControlRequest c;
        c.request_type = p[0];
        c.request = p[1];
        c.value = static_cast<uint16_t>(p[2] | p[3] << 8);
        c.index = static_cast<uint16_t>(p[4] | p[5] << 8);
        c.data.assign(p + 8, p + urb->buffer_length);
        dev->control.push_back(std::move(c));
        urb->actual_length = urb->buffer_length - 8;
        urb->status = 0;
        dev->done.push_back(urb_data);
        umockdev_ioctl_data_unref(buf);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      if (urb->type != USBDEVFS_URB_TYPE_BULK) {
        umockdev_ioctl_data_unref(buf);
        umockdev_ioctl_data_unref(urb_data);
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return TRUE;
      }
      if (urb->endpoint & 0x80) {
        dev->pending_in.push_back(urb_data);
        dev->fill_pending();
      } else if (dev->stall_next_out) {
        dev->stall_next_out = false;
        urb->actual_length = 0;
        urb->status = -EPIPE;
        dev->done.push_back(urb_data);
      } else {
        const auto* p = static_cast<const uint8_t*>(buf->data);
        dev->received.insert(dev->received.end(), p, p + urb->buffer_length);
        urb->actual_length = urb->buffer_length;
        urb->status = 0;
        dev->done.push_back(urb_data);
        if (dev->marlin) {
          for (int i = 0; i < urb->buffer_length; ++i)
            if (p[i] == '\n')
              for (char ch : std::string("ok\n")) dev->to_host.push_back(static_cast<uint8_t>(ch));
          dev->fill_pending();
        }
      }
      umockdev_ioctl_data_unref(buf);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_DISCARDURB: {
      const gulong addr = *reinterpret_cast<gulong*>(arg->data);
      auto it = std::find_if(dev->pending_in.begin(), dev->pending_in.end(),
                             [&](UMockdevIoctlData* d) { return d->client_addr == addr; });
      if (it == dev->pending_in.end()) {
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return TRUE;
      }
      ++dev->discards;
      auto* urb = reinterpret_cast<usbdevfs_urb*>((*it)->data);
      urb->status = -ENOENT;
      urb->actual_length = 0;
      dev->done.push_back(*it);
      dev->pending_in.erase(it);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_REAPURB:
    case USBDEVFS_REAPURBNDELAY: {
      if (dev->done.empty()) {
        umockdev_ioctl_client_complete(client, -1, dev->gone ? ENODEV : EAGAIN);
        return TRUE;
      }
      UMockdevIoctlData* urb_data = dev->done.front();
      dev->done.pop_front();
      UMockdevIoctlData* ptr = umockdev_ioctl_data_resolve(arg, 0, sizeof(gpointer), nullptr);
      umockdev_ioctl_data_set_ptr(ptr, 0, urb_data);
      umockdev_ioctl_data_unref(ptr);
      umockdev_ioctl_data_unref(urb_data);
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    default:
      return FALSE;
  }
}

// The registry's libusb backend (on umockdev's devices); null, and a test failure, without it.
std::unique_ptr<UsbBackend> libusb_backend() {
  auto created = create_usb_backend("libusb");
  if (!created) {
    ADD_FAILURE() << created.error();
    return nullptr;
  }
  return std::move(created).value();
}

class LibusbUmockdev : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* preload = std::getenv("LD_PRELOAD");
    if (!preload || !std::strstr(preload, "libumockdev-preload"))
      GTEST_SKIP() << "not under umockdev-wrapper (LD_PRELOAD of libumockdev-preload missing)";
    testbed_ = umockdev_testbed_new();
    handler_ = umockdev_ioctl_base_new();
    g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(handle_ioctl), &printer_);
  }
  void TearDown() override {
    if (handler_) g_object_unref(handler_);
    if (testbed_) g_object_unref(testbed_);
  }

  // Adds a USB device at bus 1 address `devnum` with the given configuration descriptor.
  std::string add_device(int devnum, const std::vector<uint8_t>& config,
                         const std::vector<uint8_t>& device = device_descriptor()) {
    char node[64], path[64];
    std::snprintf(node, sizeof node, "/dev/bus/usb/001/%03d", devnum);
    std::snprintf(path, sizeof path, "/devices/usb1/1-%d", devnum);
    EXPECT_TRUE(umockdev_testbed_attach_ioctl(testbed_, node, handler_, nullptr));
    std::vector<uint8_t> descriptors = device;
    descriptors.insert(descriptors.end(), config.begin(), config.end());
    std::string spec =
        std::string("P: ") + path + "\nN: " + (node + 5) +
        "\nE: SUBSYSTEM=usb\nE: DRIVER=usb\nE: DEVTYPE=usb_device\n"
        "E: BUSNUM=001\nE: DEVNUM=" +
        std::to_string(devnum) + "\nE: DEVNAME=" + node +
        "\nA: busnum=1\\n\nA: devnum=" + std::to_string(devnum) +
        "\\n\nA: bConfigurationValue=1\\n\nA: speed=480\\n\nH: descriptors=" + hex(descriptors) +
        "\n";
    EXPECT_TRUE(umockdev_testbed_add_from_string(testbed_, spec.c_str(), nullptr));
    return std::string("/sys") + path;
  }

  // Sends `request` over bulk OUT and checks the emulated printer got it byte for byte, then
  // has the printer answer `reply` and checks bulk IN (read in `read_size` bytes) returns it.
  void round_trip(UsbDevice& device, const std::string& request, const std::string& reply,
                  size_t read_size) {
    std::vector<uint8_t> out(request.begin(), request.end());
    UsbTransfer t = device.bulk_write(out, 1000ms);
    EXPECT_EQ(t.status, UsbStatus::kOk);
    EXPECT_EQ(t.transferred, out.size());
    {
      std::lock_guard lock(printer_.mutex);
      EXPECT_EQ(printer_.received, out);
      printer_.to_host.assign(reply.begin(), reply.end());
    }
    std::vector<uint8_t> in(read_size);
    t = device.bulk_read(in, 1000ms);
    EXPECT_EQ(t.status, UsbStatus::kOk);
    EXPECT_EQ(std::string(in.begin(), in.begin() + t.transferred), reply);
  }

  UMockdevTestbed* testbed_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  EmulatedPrinter printer_;
};

TEST_F(LibusbUmockdev, EnumeratesClaimsAndTransfers) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = libusb_backend();
  ASSERT_NE(backend, nullptr);
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].vendor, 0x1d50);
  EXPECT_EQ(found[0].product, 0x3d3d);
  EXPECT_EQ(found[0].bus, 1);
  EXPECT_EQ(found[0].address, 2);
  EXPECT_EQ(found[0].interface.bulk_in, 0x81);
  EXPECT_EQ(found[0].interface.bulk_out, 0x02);

  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  EXPECT_GE(printer_.claims.load(), 1);

  round_trip(*device, "POST /ipp/print HTTP/1.1\r\nHost: localhost\r\n\r\n",
             "HTTP/1.1 200 OK\r\n\r\n", 512);
}

TEST_F(LibusbUmockdev, ReadTimeoutReportsZeroTransferred) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  std::vector<uint8_t> in(64);
  const auto start = std::chrono::steady_clock::now();
  UsbTransfer t = device->bulk_read(in, 100ms);
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(t.status, UsbStatus::kTimeout);
  EXPECT_EQ(t.transferred, 0u);
  EXPECT_GE(waited, 90ms);
  EXPECT_GE(printer_.discards.load(), 1);  // libusb cancelled the URB after the timeout
}

TEST_F(LibusbUmockdev, CancelPendingCancelsTheTransferInFlight) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::shared_ptr<UsbDevice> device = std::move(opened).value();
  std::thread canceller([&] {
    std::this_thread::sleep_for(150ms);
    device->cancel_pending();  // libusb_cancel_transfer: the kernel discards the URB
  });
  std::vector<uint8_t> in(64);
  const auto start = std::chrono::steady_clock::now();
  UsbTransfer t = device->bulk_read(in, 5000ms);
  const auto waited = std::chrono::steady_clock::now() - start;
  canceller.join();
  EXPECT_EQ(t.status, UsbStatus::kCancelled);
  EXPECT_EQ(t.transferred, 0u);
  EXPECT_LT(waited, 2000ms);
  EXPECT_EQ(printer_.discards.load(), 1);
}

TEST_F(LibusbUmockdev, StallIsReportedAndClearHaltReachesTheDevice) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::shared_ptr<UsbDevice> device = std::move(opened).value();
  printer_.stall_next_out = true;
  std::vector<uint8_t> out(100, 0x55);
  // write_all sees LIBUSB_ERROR_PIPE, clears the halt and resends the whole chunk.
  UsbTransfer t = write_all(*device, out, 500ms, 2000ms);
  EXPECT_EQ(t.status, UsbStatus::kOk);
  EXPECT_EQ(t.transferred, out.size());
  EXPECT_EQ(printer_.clear_halts.load(), 1);
  std::lock_guard lock(printer_.mutex);
  EXPECT_EQ(printer_.received, out);
}

TEST_F(LibusbUmockdev, UnpluggedDeviceIsNoDevice) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  {
    std::lock_guard lock(printer_.mutex);
    printer_.gone = true;
  }
  std::vector<uint8_t> out(10, 1);
  EXPECT_EQ(device->bulk_write(out, 500ms).status, UsbStatus::kNoDevice);
}

TEST_F(LibusbUmockdev, GarbageAndNonPrinterDescriptorsAreRefused) {
  auto garbage = ipp_usb_config_descriptor();
  garbage[9 + 4] = 3;  // three endpoints declared, two present
  add_device(2, garbage);
  auto usblp = ipp_usb_config_descriptor();
  usblp[9 + 7] = 2;  // plain bidirectional printer, not IPP-USB
  add_device(3, usblp);
  auto backend = libusb_backend();
  EXPECT_TRUE(backend->enumerate().empty());
}

TEST_F(LibusbUmockdev, HotplugReportsArrivalAndRemoval) {
  auto backend = libusb_backend();
  std::vector<std::pair<HotplugEvent, UsbDeviceId>> events;
  if (!backend->set_hotplug_callback([&](HotplugEvent e, const UsbDeviceId& id) {
        events.push_back({e, id});
      }))
    GTEST_SKIP() << "libusb reports no hotplug capability";
  const std::string syspath = add_device(4, ipp_usb_config_descriptor());
  for (int i = 0; i < 50 && events.empty(); ++i) backend->handle_events(20ms);
  ASSERT_FALSE(events.empty()) << "no arrival event from the udev monitor";
  EXPECT_EQ(events[0].first, HotplugEvent::kArrived);
  EXPECT_EQ(events[0].second.address, 4);
  EXPECT_EQ(events[0].second.interface.bulk_out, 0x02);
  umockdev_testbed_uevent(testbed_, syspath.c_str(), "remove");
  umockdev_testbed_remove_device(testbed_, syspath.c_str());
  for (int i = 0; i < 50 && events.size() < 2; ++i) backend->handle_events(20ms);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].first, HotplugEvent::kLeft);
  EXPECT_EQ(events[1].second.address, 4);
}

}  // namespace

namespace {

// ---- CDC-ACM (Marlin boards): the second kind of device the backend finds.

TEST_F(LibusbUmockdev, CdcAcmPortIsFoundClaimedAndTakesTheLineCoding) {
  add_device(5, cdc_acm_config_descriptor(), prusa_device_descriptor());
  auto backend = libusb_backend();
  ASSERT_NE(backend, nullptr);
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].vendor, 0x2c99);
  EXPECT_EQ(found[0].product, 0x0002);
  EXPECT_EQ(found[0].kind, UsbInterfaceKind::kCdcAcm);
  EXPECT_EQ(found[0].control_interface, 0);
  EXPECT_EQ(found[0].interface.number, 1);
  EXPECT_EQ(found[0].interface.bulk_in, 0x81);
  EXPECT_EQ(found[0].interface.bulk_out, 0x02);
  EXPECT_EQ(found[0].describe(), "bus 1 addr 5 (2c99:0002) if 0+1 (cdc-acm)");

  {
    auto opened = backend->open(found[0]);
    ASSERT_TRUE(opened) << to_string(opened.error());
    std::unique_ptr<UsbDevice> device = std::move(opened).value();
    {
      std::lock_guard lock(printer_.mutex);
      EXPECT_EQ(printer_.claimed, (std::vector<unsigned>{0, 1}));  // control, then data
    }
    LineCoding coding;
    coding.baud = 250000;
    ASSERT_TRUE(configure_cdc_acm(*device, cdc_acm_port_of(device->id()), coding));
    {
      std::lock_guard lock(printer_.mutex);
      ASSERT_EQ(printer_.control.size(), 2u);
      const ControlRequest& line = printer_.control[0];
      EXPECT_EQ(line.request_type, 0x21);
      EXPECT_EQ(line.request, 0x20);  // SET_LINE_CODING
      EXPECT_EQ(line.index, 0);       // the control interface
      EXPECT_EQ(line.data, (std::vector<uint8_t>{0x90, 0xd0, 0x03, 0x00, 0, 0, 8}));  // 250000 8N1
      const ControlRequest& state = printer_.control[1];
      EXPECT_EQ(state.request, 0x22);  // SET_CONTROL_LINE_STATE
      EXPECT_EQ(state.value, 3);       // DTR | RTS
      EXPECT_TRUE(state.data.empty());
    }
    round_trip(*device, numbered_line(0, "M110 N0") + "\n", "start\nok\n", 64);
  }
  std::lock_guard lock(printer_.mutex);
  std::vector<unsigned> released = printer_.released;
  std::sort(released.begin(), released.end());
  EXPECT_EQ(released, (std::vector<unsigned>{0, 1}));  // both given back on close
}

TEST_F(LibusbUmockdev, MarlinStreamRunsOverTheCdcAcmBulkPair) {
  add_device(5, cdc_acm_config_descriptor(), prusa_device_descriptor());
  printer_.marlin = true;
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  ASSERT_TRUE(configure_cdc_acm(*device, cdc_acm_port_of(device->id()), LineCoding{}));
  std::string gcode = "; sliced\nG28 ; home\nM104 S215\n";
  for (int i = 0; i < 200; ++i) gcode += "G1 X" + std::to_string(i % 50) + " Y10 E0.5\n";
  const GcodeProgram program = parse_gcode(gcode);
  ASSERT_EQ(program.commands.size(), 202u);
  MarlinStreamer streamer;
  const StreamProgress done = streamer.run(*device, program);
  EXPECT_EQ(done.state, StreamState::kDone) << done.message;
  EXPECT_EQ(done.acked_lines, 202);
  EXPECT_LE(done.max_in_flight, 4);
  // What reached the device: M110, then every command once, numbered and checksummed.
  std::lock_guard lock(printer_.mutex);
  std::vector<ReceivedLine> lines;
  std::string text(printer_.received.begin(), printer_.received.end());
  for (std::size_t start = 0, end; (end = text.find('\n', start)) != std::string::npos;
       start = end + 1)
    lines.push_back(parse_received_line(text.substr(start, end - start)));
  ASSERT_EQ(lines.size(), 203u);
  EXPECT_EQ(lines[0].command, "M110 N0");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_TRUE(lines[i].checksum_ok) << i;
    EXPECT_EQ(lines[i].number, static_cast<long>(i));
    EXPECT_EQ(lines[i].command, program.commands[i - 1]);
  }
}

TEST_F(LibusbUmockdev, CdcAcmUnplugAndStallMapToNoDeviceAndClearHalt) {
  add_device(5, cdc_acm_config_descriptor(), prusa_device_descriptor());
  auto backend = libusb_backend();
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  auto opened = backend->open(found[0]);
  ASSERT_TRUE(opened) << to_string(opened.error());
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  printer_.stall_next_out = true;
  std::vector<uint8_t> out(40, 'G');
  UsbTransfer t = write_all(*device, out, 500ms, 2000ms);
  EXPECT_EQ(t.status, UsbStatus::kOk);
  EXPECT_EQ(printer_.clear_halts.load(), 1);
  {
    std::lock_guard lock(printer_.mutex);
    printer_.gone = true;
  }
  EXPECT_EQ(device->bulk_write(out, 500ms).status, UsbStatus::kNoDevice);
  const auto lost = configure_cdc_acm(*device, cdc_acm_port_of(device->id()), LineCoding{});
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.error(), UsbStatus::kNoDevice);
}

TEST_F(LibusbUmockdev, BadCdcAcmDescriptorsAreRefusedWithAReason) {
  // The Union functional descriptor names interface 2 as the data interface, not 1.
  auto wrong_union = cdc_acm_config_descriptor();
  const std::size_t union_at = 9 + 9 + 5 + 5 + 4;
  ASSERT_EQ(wrong_union[union_at + 2], 6);  // Union subtype
  wrong_union[union_at + 4] = 2;
  add_device(6, wrong_union, prusa_device_descriptor());
  // The data interface has only a bulk IN endpoint (the OUT one is an interrupt endpoint).
  auto no_out = cdc_acm_config_descriptor();
  no_out[no_out.size() - 4] = 3;
  add_device(7, no_out, prusa_device_descriptor());
  auto backend = libusb_backend();
  EXPECT_TRUE(backend->enumerate().empty());
  const auto rejected = backend->rejected();
  auto mentions = [&](const std::string& what) {
    return std::any_of(rejected.begin(), rejected.end(),
                       [&](const std::string& r) { return r.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(mentions("addr 6")) << ::testing::PrintToString(rejected);
  EXPECT_TRUE(mentions("Union descriptor does not include data interface 1"));
  EXPECT_TRUE(mentions("addr 7"));
  EXPECT_TRUE(mentions("one bulk IN and one bulk OUT"));
}

TEST_F(LibusbUmockdev, HotplugReportsACdcAcmArrival) {
  auto backend = libusb_backend();
  std::vector<std::pair<HotplugEvent, UsbDeviceId>> events;
  if (!backend->set_hotplug_callback([&](HotplugEvent e, const UsbDeviceId& id) {
        events.push_back({e, id});
      }))
    GTEST_SKIP() << "libusb reports no hotplug capability";
  const std::string syspath = add_device(8, cdc_acm_config_descriptor(), prusa_device_descriptor());
  for (int i = 0; i < 50 && events.empty(); ++i) backend->handle_events(20ms);
  ASSERT_FALSE(events.empty()) << "no arrival event from the udev monitor";
  EXPECT_EQ(events[0].first, HotplugEvent::kArrived);
  EXPECT_EQ(events[0].second.kind, UsbInterfaceKind::kCdcAcm);
  EXPECT_EQ(events[0].second.control_interface, 0);
  umockdev_testbed_uevent(testbed_, syspath.c_str(), "remove");
  umockdev_testbed_remove_device(testbed_, syspath.c_str());
  for (int i = 0; i < 50 && events.size() < 2; ++i) backend->handle_events(20ms);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].first, HotplugEvent::kLeft);
}

}  // namespace
