#include <gtest/gtest.h>

#include <thread>

#include <random>

#include "printer_link/printer_driver.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "printer_link/sim/simulated_backends.h"
#include "printer_link/usb_backend.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::printer;

TEST(UsbDescriptor, ValidIppUsbInterfaceIsFound) {
  const auto config = parse_config_descriptor(ipp_usb_config_descriptor());
  ASSERT_TRUE(config) << config.error();
  std::vector<std::string> rejected;
  auto found = find_ipp_usb_interfaces(*config, &rejected);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].bulk_in, 0x81);
  EXPECT_EQ(found[0].bulk_out, 0x02);
  EXPECT_EQ(found[0].max_packet_in, 512);
  EXPECT_EQ(found[0].config_value, 1);
  EXPECT_TRUE(rejected.empty());
}

TEST(UsbDescriptor, PlainPrinterProtocolIsNotIppUsb) {
  auto raw = ipp_usb_config_descriptor();
  raw[9 + 7] = 2;  // bInterfaceProtocol 2: bidirectional usblp, not IPP-USB
  const auto config = parse_config_descriptor(raw);
  ASSERT_TRUE(config);
  EXPECT_TRUE(find_ipp_usb_interfaces(*config, nullptr).empty());
}

TEST(UsbDescriptor, StructuralGarbageIsRefusedWithAReason) {
  const auto good = ipp_usb_config_descriptor();
  struct Case {
    const char* what;
    std::size_t offset;
    uint8_t value;
    const char* expect;
  };
  const Case cases[] = {
      {"wTotalLength too big", 2, 200, "wTotalLength"},
      {"zero-length descriptor", 9, 0, "bLength"},
      {"interface runs past end", 9, 40, "past wTotalLength"},
      {"too many endpoints declared", 9 + 4, 3, "endpoints"},
      {"wrong config type", 1, 4, "not a configuration"},
  };
  for (const Case& c : cases) {
    auto raw = good;
    raw[c.offset] = c.value;
    const auto config = parse_config_descriptor(raw);
    ASSERT_FALSE(config) << c.what;
    EXPECT_NE(config.error().find(c.expect), std::string::npos) << c.what << ": " << config.error();
  }
  EXPECT_FALSE(parse_config_descriptor(std::span(good).first(5)));
}

TEST(UsbDescriptor, SemanticGarbageIsRejected) {
  auto two_in = ipp_usb_config_descriptor();
  two_in[27 + 2] = 0x83;  // OUT endpoint turned into a second IN
  auto bad_packet = ipp_usb_config_descriptor(500);
  auto ep_zero = ipp_usb_config_descriptor();
  ep_zero[18 + 2] = 0x80;  // IN endpoint number 0
  for (const auto& raw : {two_in, bad_packet, ep_zero}) {
    const auto config = parse_config_descriptor(raw);
    ASSERT_TRUE(config);
    std::vector<std::string> rejected;
    EXPECT_TRUE(find_ipp_usb_interfaces(*config, &rejected).empty());
    EXPECT_EQ(rejected.size(), 1u);
  }
}

TEST(UsbDescriptor, RandomBytesNeverCrashAndRarelyPass) {
  std::mt19937 rng(1234);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> raw = ipp_usb_config_descriptor();
    // Mutate a few bytes of a valid descriptor, or make it entirely random.
    if (i % 2) {
      for (auto& b : raw) b = static_cast<uint8_t>(rng());
    } else {
      for (int k = 0; k < 3; ++k) raw[rng() % raw.size()] = static_cast<uint8_t>(rng());
    }
    raw.resize(rng() % (raw.size() + 8));
    const auto config = parse_config_descriptor(raw);
    if (config) {
      for (const IppUsbInterface& intf : find_ipp_usb_interfaces(*config, nullptr)) {
        ++accepted;
        EXPECT_TRUE(intf.bulk_in & 0x80);
        EXPECT_FALSE(intf.bulk_out & 0x80);
        EXPECT_NE(intf.bulk_in & 0x0f, 0);
      }
    } else {
      EXPECT_FALSE(config.error().empty());
    }
  }
  EXPECT_LT(accepted, 20000 / 4);
}

TEST(UsbBackendRegistry, BuiltinsAreRegisteredByName) {
  register_simulated_backends();  // "fake" comes from the simulation library
  auto names = usb_backend_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "libusb"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "fake"), names.end());
  const auto none = create_usb_backend("no-such-backend");
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error(), "no USB backend no-such-backend");
  auto fake = create_usb_backend("fake", "127.0.0.1:9");
  ASSERT_TRUE(fake) << fake.error();
  EXPECT_EQ((*fake)->enumerate().size(), 1u);
  EXPECT_TRUE(register_usb_backend("extra", [](const std::string&) {
    return std::unique_ptr<UsbBackend>(std::make_unique<FakeUsbBackend>());
  }));
  EXPECT_FALSE(register_usb_backend("extra", nullptr));   // names are unique
  EXPECT_TRUE(create_usb_backend("extra"));               // the first registration stays
  EXPECT_FALSE(register_usb_backend("libusb", nullptr));  // built-ins too
}

TEST(FakeUsb, GarbageDescriptorsHideThePrinterAndSayWhy) {
  auto printer = std::make_shared<FakePrinter>("127.0.0.1", 9);
  auto raw = ipp_usb_config_descriptor();
  raw[2] = 0xff;
  printer->set_descriptors(raw);
  FakeUsbBackend backend;
  backend.add_printer(printer);
  EXPECT_TRUE(backend.enumerate().empty());
  ASSERT_EQ(backend.rejected().size(), 1u);
  EXPECT_NE(backend.rejected()[0].find("wTotalLength"), std::string::npos);
}

TEST(FakeUsb, SecondClaimIsBusyAndUnplugIsNoDevice) {
  auto printer = std::make_shared<FakePrinter>("127.0.0.1", 9);
  FakeUsbBackend backend;
  backend.add_printer(printer);
  auto ids = backend.enumerate();
  ASSERT_EQ(ids.size(), 1u);
  auto opened = backend.open(ids[0]);
  ASSERT_TRUE(opened);
  std::unique_ptr<UsbDevice> first = std::move(opened).value();
  const auto second = backend.open(ids[0]);
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error(), UsbStatus::kBusy);
  printer->unplug();
  uint8_t buf[16];
  EXPECT_EQ(first->bulk_read(buf, std::chrono::milliseconds(10)).status, UsbStatus::kNoDevice);
  EXPECT_EQ(first->bulk_write(buf, std::chrono::milliseconds(10)).status, UsbStatus::kNoDevice);
  EXPECT_TRUE(backend.enumerate().empty());
  std::vector<HotplugEvent> events;
  backend.set_hotplug_callback([&](HotplugEvent e, const UsbDeviceId&) { events.push_back(e); });
  printer->plug();
  backend.handle_events(std::chrono::milliseconds(10));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0], HotplugEvent::kLeft);
  EXPECT_EQ(events[1], HotplugEvent::kArrived);
  auto again = backend.enumerate();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NE(again[0].address, ids[0].address);  // re-enumerated at a new address
}

TEST(FakeUsb, CancelPendingEndsATransferInFlightAndNotTheNextOne) {
  auto printer = std::make_shared<FakePrinter>("127.0.0.1", 9);
  printer->set_write_delay(std::chrono::milliseconds(3000));
  FakeUsbBackend backend;
  backend.add_printer(printer);
  auto ids = backend.enumerate();
  ASSERT_EQ(ids.size(), 1u);
  auto opened = backend.open(ids[0]);
  ASSERT_TRUE(opened);
  std::shared_ptr<UsbDevice> device = std::move(opened).value();
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    device->cancel_pending();
  });
  uint8_t buf[64] = {};
  const auto start = std::chrono::steady_clock::now();
  const UsbTransfer t = device->bulk_write(buf, std::chrono::milliseconds(5000));
  const auto took = std::chrono::steady_clock::now() - start;
  canceller.join();
  EXPECT_EQ(t.status, UsbStatus::kCancelled);
  EXPECT_EQ(t.transferred, 0u);
  EXPECT_EQ(printer->bytes_out(), 0u);
  EXPECT_LT(took, std::chrono::milliseconds(1000));
  EXPECT_GE(took, std::chrono::milliseconds(90));
  // A cancel affects what was in flight, not later transfers: this read times out normally.
  EXPECT_EQ(device->bulk_read(buf, std::chrono::milliseconds(20)).status, UsbStatus::kTimeout);
}

TEST(PrinterReasons, MapToStaffMessages) {
  std::string msg;
  EXPECT_EQ(classify_printer(5, {"media-empty-error"}, &msg), PrinterCondition::kOutOfMaterial);
  EXPECT_NE(msg.find("Out of material"), std::string::npos);
  EXPECT_EQ(classify_printer(5, {"marker-supply-empty-error"}, &msg),
            PrinterCondition::kOutOfMaterial);
  EXPECT_EQ(classify_printer(5, {"material-empty"}, &msg), PrinterCondition::kOutOfMaterial);
  EXPECT_EQ(classify_printer(5, {"door-open-error"}, &msg), PrinterCondition::kDoorOpen);
  EXPECT_NE(msg.find("door"), std::string::npos);
  EXPECT_EQ(classify_printer(5, {"offline-report", "paused"}, &msg), PrinterCondition::kOffline);
  EXPECT_EQ(classify_printer(3, {"none"}, &msg), PrinterCondition::kReady);
  EXPECT_EQ(classify_printer(4, {"none"}, &msg), PrinterCondition::kBusy);
  // Empty is empty whatever the severity; "low" does not stop an idle printer.
  EXPECT_EQ(classify_printer(3, {"media-empty-report"}, &msg), PrinterCondition::kOutOfMaterial);
  EXPECT_EQ(classify_printer(3, {"media-low-warning"}, &msg), PrinterCondition::kReady);
  EXPECT_EQ(classify_printer(5, {"fan-failure-error"}, &msg), PrinterCondition::kError);
  EXPECT_NE(msg.find("fan-failure"), std::string::npos);
}

TEST(UsbPrinterPort, PrinterSelectionByUsbId) {
  const std::string dir = cs::testing::make_temp_dir("port");
  auto backend = std::make_shared<FakeUsbBackend>();
  backend->add_printer(std::make_shared<FakePrinter>("127.0.0.1", 9));
  for (const char* id : {"", "1d50:3d3d", "1D50:3D3D", "1d50:3d3d:FAKE-3D-0001"}) {
    UsbPrinterPort port(backend, dir, id);
    const auto target = port.acquire();
    ASSERT_TRUE(target) << id << ": " << target.error().message;
    EXPECT_EQ(target->host, dir + "/ipp-usb.sock");
  }
  for (const char* id : {"04f9:2042", "1d50:3d3d:OTHER"}) {
    UsbPrinterPort port(backend, dir, id);
    const auto target = port.acquire();
    ASSERT_FALSE(target) << id;
    EXPECT_EQ(target.error().code, DriverErrc::kNoPrinter) << id;
  }
  cs::testing::remove_tree(dir);
}
