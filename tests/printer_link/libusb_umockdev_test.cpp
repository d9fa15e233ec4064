// The libusb backend against an emulated printer-class USB device (umockdev). The test plays
// the kernel's usbfs: it answers the ioctls libusb issues (claim, submit/reap URBs, clear
// halt), so enumeration, hotplug, claim, bulk transfers, timeouts, stalls and unplug go
// through libusb's real Linux code path. Runs under umockdev-wrapper (LD_PRELOAD).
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

#include "printer_link/fake_usb_backend.h"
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

// The emulated device: what the host wrote to bulk OUT, what it will answer on bulk IN.
struct EmulatedPrinter {
  std::mutex mutex;
  std::vector<uint8_t> received;
  std::deque<uint8_t> to_host;
  std::deque<UMockdevIoctlData*> done;         // URBs ready to reap
  std::vector<UMockdevIoctlData*> pending_in;  // IN URBs waiting for data
  bool stall_next_out = false;
  bool gone = false;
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
    case USBDEVFS_DISCONNECT_CLAIM:
      ++dev->claims;
      umockdev_ioctl_client_complete(client, dev->gone ? -1 : 0, dev->gone ? ENODEV : 0);
      return TRUE;
    case USBDEVFS_RELEASEINTERFACE:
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
  std::string add_device(int devnum, const std::vector<uint8_t>& config) {
    char node[64], path[64];
    std::snprintf(node, sizeof node, "/dev/bus/usb/001/%03d", devnum);
    std::snprintf(path, sizeof path, "/devices/usb1/1-%d", devnum);
    EXPECT_TRUE(umockdev_testbed_attach_ioctl(testbed_, node, handler_, nullptr));
    std::vector<uint8_t> descriptors = device_descriptor();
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

  UMockdevTestbed* testbed_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  EmulatedPrinter printer_;
};

TEST_F(LibusbUmockdev, EnumeratesClaimsAndTransfers) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = create_usb_backend("libusb");
  ASSERT_NE(backend, nullptr);
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].vendor, 0x1d50);
  EXPECT_EQ(found[0].product, 0x3d3d);
  EXPECT_EQ(found[0].bus, 1);
  EXPECT_EQ(found[0].address, 2);
  EXPECT_EQ(found[0].interface.bulk_in, 0x81);
  EXPECT_EQ(found[0].interface.bulk_out, 0x02);

  UsbStatus status = UsbStatus::kIo;
  auto device = backend->open(found[0], &status);
  ASSERT_NE(device, nullptr) << to_string(status);
  EXPECT_GE(printer_.claims.load(), 1);

  const std::string request = "POST /ipp/print HTTP/1.1\r\nHost: localhost\r\n\r\n";
  std::vector<uint8_t> out(request.begin(), request.end());
  UsbTransfer t = device->bulk_write(out, 1000ms);
  EXPECT_EQ(t.status, UsbStatus::kOk);
  EXPECT_EQ(t.transferred, out.size());
  {
    std::lock_guard lock(printer_.mutex);
    EXPECT_EQ(printer_.received, out);
    const std::string reply = "HTTP/1.1 200 OK\r\n\r\n";
    printer_.to_host.assign(reply.begin(), reply.end());
  }
  std::vector<uint8_t> in(512);
  t = device->bulk_read(in, 1000ms);
  EXPECT_EQ(t.status, UsbStatus::kOk);
  EXPECT_EQ(std::string(in.begin(), in.begin() + t.transferred), "HTTP/1.1 200 OK\r\n\r\n");
}

TEST_F(LibusbUmockdev, ReadTimeoutReportsZeroTransferred) {
  add_device(2, ipp_usb_config_descriptor());
  auto backend = create_usb_backend("libusb");
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  UsbStatus status;
  auto device = backend->open(found[0], &status);
  ASSERT_NE(device, nullptr);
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
  auto backend = create_usb_backend("libusb");
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  UsbStatus status;
  std::shared_ptr<UsbDevice> device = backend->open(found[0], &status);
  ASSERT_NE(device, nullptr);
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
  auto backend = create_usb_backend("libusb");
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  UsbStatus status;
  std::shared_ptr<UsbDevice> device = backend->open(found[0], &status);
  ASSERT_NE(device, nullptr);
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
  auto backend = create_usb_backend("libusb");
  auto found = backend->enumerate();
  ASSERT_EQ(found.size(), 1u);
  UsbStatus status;
  auto device = backend->open(found[0], &status);
  ASSERT_NE(device, nullptr);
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
  auto backend = create_usb_backend("libusb");
  EXPECT_TRUE(backend->enumerate().empty());
}

TEST_F(LibusbUmockdev, HotplugReportsArrivalAndRemoval) {
  auto backend = create_usb_backend("libusb");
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
