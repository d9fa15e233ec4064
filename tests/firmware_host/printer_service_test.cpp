// The kiosk's print side over an injected printer: jobs go from the queue to the printer, the
// printer's build volume replaces the configured one, and a missing printer is a status line.
#include "firmware_host/printer_service.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/doubles/stub_printer_driver.h"
#include "tests/printer_link/ipp_test_printer.h"  // make_temp_dir

namespace cs::kiosk {
namespace {

using namespace std::chrono_literals;

KioskConfig config_in(const std::string& dir) {
  KioskConfig config;
  config.state_dir = dir;
  for (double& side : config.printer_build_volume_mm) side = 150;
  std::filesystem::create_directories(dir + "/run");
  return config;
}

TEST(PrinterService, SendsQueuedJobsToTheInjectedPrinterAndLearnsItsBuildVolume) {
  const KioskConfig config = config_in(cs::testing::make_temp_dir("printer-service"));
  auto driver = std::make_shared<cs::testing::StubPrinterDriver>(180, 170, 160);
  PrinterService printer(config, [driver]() -> PrinterService::DriverFactory::result_type {
    return std::shared_ptr<printer::PrinterDriver>(driver);
  });
  std::string error;
  ASSERT_TRUE(printer.open_queue(&error)) << error;
  const std::string model = config.state_dir + "/creature.3mf";
  std::ofstream(model) << "3mf";
  const auto queued =
      printer.with_queue([&](printer::JobQueue& q) { return q.enqueue("s1", "K7Q-4M2", model); });
  ASSERT_TRUE(queued) << queued.error().message;
  EXPECT_EQ(printer.build_volume(), (std::array<double, 3>{150, 150, 150}));  // not asked yet

  printer.start_threads();
  ASSERT_TRUE(printer.wait_until_idle(20s, {}));
  const auto job = printer.job(queued->job_id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, printer::JobState::kDone) << job->message;
  ASSERT_EQ(driver->submitted().size(), 1u);
  EXPECT_EQ(driver->submitted()[0].job_name, "K7Q-4M2");
  EXPECT_EQ(driver->submitted()[0].document_path, model);
  // Idle, the printer is asked its printer-volume-supported (within 2 s).
  for (int i = 0; i < 100 && printer.build_volume()[0] != 180; ++i)
    std::this_thread::sleep_for(50ms);
  EXPECT_EQ(printer.build_volume(), (std::array<double, 3>{180, 170, 160}));
  EXPECT_EQ(printer.status(), "printer: ready");
  printer.stop();
}

TEST(PrinterService, WithoutAPrinterTheStatusSaysWhyAndJobsWait) {
  const KioskConfig config = config_in(cs::testing::make_temp_dir("printer-service-none"));
  PrinterService printer(config, []() -> PrinterService::DriverFactory::result_type {
    return cs::Unexpected(std::string("no USB backend libusb"));
  });
  std::string error;
  ASSERT_TRUE(printer.open_queue(&error)) << error;
  printer.start_threads();
  for (int i = 0; i < 100 && printer.status() == "printer: starting"; ++i)
    std::this_thread::sleep_for(20ms);
  EXPECT_EQ(printer.status(), "printer: cannot start (no USB backend libusb)");
  printer.stop();
}

}  // namespace
}  // namespace cs::kiosk
