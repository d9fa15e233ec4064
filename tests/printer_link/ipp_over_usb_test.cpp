// The IPP driver over the fake USB device, bridged to a real ippeveprinter on loopback.
#include <cups/cups.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "printer_link/printer_driver.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "tests/printer_link/error_codes.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::printer;
using cs::testing::code_of;
using cs::testing::IppTestPrinter;
using cs::testing::job_attributes_at_printer;
using cs::testing::message_of;
using cs::testing::read_file;

namespace {

class IppOverUsb : public ::testing::Test {
 protected:
  void SetUp() override { start("/bin/true"); }
  void TearDown() override {
    driver_.reset();
    port_.reset();
    peer_.reset();
    cs::testing::remove_tree(work_);
    for (auto& d : old_dirs_) cs::testing::remove_tree(d);
  }

  void start(const std::string& command, const std::string& attributes = {}) {
    driver_.reset();
    port_.reset();
    peer_ = std::make_unique<IppTestPrinter>(command, attributes);
    ASSERT_TRUE(peer_->running()) << peer_->error();
    work_ = cs::testing::make_temp_dir("usb");
    printer_ = std::make_shared<FakePrinter>("127.0.0.1", peer_->port());
    backend_ = std::make_shared<FakeUsbBackend>();
    backend_->add_printer(printer_);
    UsbHttpBridge::Options opts;
    opts.write_timeout = std::chrono::milliseconds(200);
    opts.write_deadline = std::chrono::milliseconds(3000);
    port_ = std::make_shared<UsbPrinterPort>(backend_, work_, "", opts);
    IppDriverOptions dopts;
    dopts.io_timeout = std::chrono::milliseconds(5000);
    driver_ = make_ipp_driver(port_, dopts);
    document_ = work_ + "/creature.3mf";
    std::mt19937 rng(42);
    std::string data(300 * 1024, '\0');
    for (auto& c : data) c = static_cast<char>(rng());
    std::ofstream(document_, std::ios::binary) << data;
  }

  // Polls Get-Job-Attributes until the job is in a final state (bounded).
  PrinterJobStatus wait_final(int job_id, int max_ms = 10000) {
    PrinterJobStatus st;
    for (int waited = 0; waited < max_ms; waited += 50) {
      if (const auto now = driver_->job_status(job_id)) {
        st = *now;
        if (st.phase == JobPhase::kCompleted || st.phase == JobPhase::kAborted ||
            st.phase == JobPhase::kCanceled)
          return st;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return st;
  }

  JobTicket ticket() const {
    JobTicket t;
    t.job_name = "K7Q-4M2";
    t.document_path = document_;
    return t;
  }

  std::unique_ptr<IppTestPrinter> peer_;
  std::string work_, document_;
  std::vector<std::string> old_dirs_;
  std::shared_ptr<FakePrinter> printer_;
  std::shared_ptr<FakeUsbBackend> backend_;
  std::shared_ptr<UsbPrinterPort> port_;
  std::unique_ptr<PrinterDriver> driver_;
};

TEST_F(IppOverUsb, PrinterTakes3mfAndIsReady) {
  const auto status = driver_->query();
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_TRUE(status->supports_3mf);
  EXPECT_EQ(status->state, 3);
  EXPECT_TRUE(status->accepting_jobs);
  EXPECT_EQ(status->condition, PrinterCondition::kReady);
  EXPECT_GT(printer_->bytes_out(), 0u);  // it really went over the fake bulk endpoints
  EXPECT_GT(printer_->bytes_in(), 0u);
}

TEST_F(IppOverUsb, ValidatePrintAndTrackToCompletionByteIdentical) {
  ASSERT_TRUE(driver_->validate(ticket()));
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id) << job_id.error().message;
  EXPECT_GT(*job_id, 0);
  PrinterJobStatus st = wait_final(*job_id);
  EXPECT_EQ(st.phase, JobPhase::kCompleted);
  auto docs = peer_->documents();
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(read_file(docs[0]), read_file(document_));
  EXPECT_GT(printer_->bytes_out(), 300u * 1024);
  EXPECT_EQ(port_->reconnects(), 1);
}

TEST_F(IppOverUsb, UnplugBeforeSendSendsNothingAndRecoversAfterReplug) {
  printer_->unplug();
  const auto unplugged = driver_->submit(ticket());
  EXPECT_EQ(code_of(unplugged), DriverErrc::kNoPrinter) << message_of(unplugged);
  EXPECT_TRUE(peer_->documents().empty());
  printer_->plug();
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id) << job_id.error().message;
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kCompleted);
  ASSERT_EQ(peer_->documents().size(), 1u);
}

TEST_F(IppOverUsb, UnplugDuringSendIsATransportErrorNeverAPrint) {
  ASSERT_TRUE(driver_->query());
  printer_->unplug_at_out_byte(printer_->bytes_out() + 100 * 1024);  // mid-document
  const auto job_id = driver_->submit(ticket());
  EXPECT_EQ(code_of(job_id), DriverErrc::kTransport) << message_of(job_id);
  EXPECT_FALSE(printer_->plugged());
  EXPECT_FALSE(port_->connected());  // closed, to be rediscovered
  // Whatever ippeveprinter kept, it is not a complete copy of the model.
  for (const auto& doc : peer_->documents()) EXPECT_NE(read_file(doc), read_file(document_));
  printer_->plug();
  ASSERT_TRUE(driver_->query());
  EXPECT_EQ(port_->reconnects(), 2);
}

TEST_F(IppOverUsb, UnplugAfterSendThenJobIsTrackedAfterReplug) {
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id);
  printer_->unplug();
  const auto st = driver_->job_status(*job_id);
  // The unplug lands either before the query (no printer) or while the bridge still holds the
  // old connection (it breaks mid-exchange); both are clean failures. Seen under CI load.
  EXPECT_TRUE(code_of(st) == DriverErrc::kNoPrinter || code_of(st) == DriverErrc::kTransport)
      << (st ? "answered" : std::to_string(static_cast<int>(st.error().code))) << ": "
      << message_of(st);
  printer_->plug();
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kCompleted);
  EXPECT_EQ(peer_->documents().size(), 1u);  // printed once
}

TEST_F(IppOverUsb, StallAndPartialTimeoutDuringSendAreRecovered) {
  ASSERT_TRUE(driver_->query());
  printer_->stall_at_out_byte(printer_->bytes_out() + 50 * 1024);
  printer_->timeout_at_out_byte(printer_->bytes_out() + 200 * 1024 + 7);
  printer_->stall_next_read();
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id) << job_id.error().message;
  EXPECT_GE(printer_->halts_cleared(), 2);  // OUT stall and IN stall
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kCompleted);
  auto docs = peer_->documents();
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(read_file(docs[0]), read_file(document_));  // no byte lost or doubled
}

TEST_F(IppOverUsb, GarbageDescriptorsMeanNoPrinter) {
  auto raw = ipp_usb_config_descriptor();
  raw[9 + 4] = 5;  // claims 5 endpoints, has 2
  printer_->set_descriptors(raw);
  const auto status = driver_->query();
  EXPECT_EQ(code_of(status), DriverErrc::kNoPrinter);
  EXPECT_NE(message_of(status).find("refused"), std::string::npos) << message_of(status);
  EXPECT_EQ(printer_->bytes_out(), 0u);
}

TEST_F(IppOverUsb, OutOfMaterialAbortsTheJobAndTellsStaff) {
  const std::string script = work_ + "/empty.sh";
  std::ofstream(script) << "#!/bin/sh\necho 'STATE: +media-empty-error' >&2\nexit 1\n";
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  old_dirs_.push_back(work_);  // holds the script
  start(script);
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id);
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kAborted);
  const auto status = driver_->query();
  ASSERT_TRUE(status);
  EXPECT_EQ(status->condition, PrinterCondition::kOutOfMaterial) << status->staff_message;
}

TEST_F(IppOverUsb, BusyPrinterIsReportedBusy) {
  const std::string script = work_ + "/slow.sh";
  std::ofstream(script) << "#!/bin/sh\nsleep 2\nexit 0\n";
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  old_dirs_.push_back(work_);  // holds the script
  start(script);
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id);
  bool saw_busy = false;
  for (int i = 0; i < 20 && !saw_busy; ++i) {
    const auto status = driver_->query();
    ASSERT_TRUE(status);
    saw_busy = status->condition == PrinterCondition::kBusy;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(saw_busy);
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kCompleted);
}

// PWG 5100.21 against ippeveprinter describing a 3D printer (tests/data/printer_link): the
// driver reads the printer's materials, qualities, bases, supports and volume, and the job
// carries the 3D job template attributes the printer takes, with the loaded material.
TEST_F(IppOverUsb, ThreeDPrinterAttributesAreReadAndTheJobTemplateIsSent) {
  start("/bin/true", std::string(CS_SOURCE_DIR) + "/tests/data/printer_link/printer_3d.conf");
  if (HasFatalFailure()) return;
  const auto st = driver_->query();
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->supports_3mf);
  const Printer3dCapabilities& c = st->three_d;
  ASSERT_EQ(c.materials_ready.size(), 1u);
  EXPECT_EQ(c.materials_ready[0].key, "pla-red");
  EXPECT_EQ(c.materials_ready[0].name, "Red PLA");
  EXPECT_EQ(c.materials_ready[0].color, "red");
  EXPECT_EQ(c.materials_ready[0].min_temperature, 190);
  EXPECT_EQ(c.materials_ready[0].max_temperature, 230);
  EXPECT_EQ(c.print_quality_supported, (std::vector<int>{3, 4, 5}));
  EXPECT_TRUE(c.platform_heated);
  EXPECT_EQ(c.platform_max_c, 100);
  EXPECT_TRUE(c.accepts("print-base"));
  EXPECT_FALSE(c.accepts("print-objects"));
  EXPECT_EQ(c.print_supports_supported, (std::vector<std::string>{"none", "material", "standard"}));
  EXPECT_EQ(c.volume_x_mm, 220);
  EXPECT_EQ(c.volume_z_mm, 250);
  JobTicket t = ticket();
  t.print_quality = 5;
  t.platform_temperature_c = 60;
  t.print_base = "pedestal";  // not a value this printer supports: left out
  ASSERT_TRUE(driver_->validate(t));
  const auto job_id = driver_->submit(t);
  ASSERT_TRUE(job_id);
  EXPECT_EQ(wait_final(*job_id).phase, JobPhase::kCompleted);
  ipp_t* job = job_attributes_at_printer(peer_->port(), *job_id);
  ASSERT_NE(job, nullptr);
  EXPECT_EQ(ippGetInteger(ippFindAttribute(job, "print-quality", IPP_TAG_ENUM), 0), 5);
  EXPECT_EQ(ippGetInteger(ippFindAttribute(job, "platform-temperature", IPP_TAG_INTEGER), 0), 60);
  EXPECT_STREQ(ippGetString(ippFindAttribute(job, "print-supports", IPP_TAG_KEYWORD), 0, nullptr),
               "standard");
  EXPECT_EQ(ippFindAttribute(job, "print-base", IPP_TAG_ZERO), nullptr);
  ipp_attribute_t* materials = ippFindAttribute(job, "materials-col", IPP_TAG_BEGIN_COLLECTION);
  ASSERT_NE(materials, nullptr);
  ipp_t* material = ippGetCollection(materials, 0);
  EXPECT_STREQ(ippGetString(ippFindAttribute(material, "material-key", IPP_TAG_ZERO), 0, nullptr),
               "pla-red");
  EXPECT_STREQ(ippGetString(ippFindAttribute(material, "material-color", IPP_TAG_ZERO), 0, nullptr),
               "red");
  ippDelete(job);
  EXPECT_EQ(read_file(peer_->documents().at(0)), read_file(document_));
}

// print-base: the kiosk's brim under a toy that stands on its own feet, none under a toy that
// the build gave a plinth (report.json print.base.plinth): a brim there only has to be cut off.
TEST_F(IppOverUsb, AToyOnItsOwnPlinthIsPrintedWithoutAPrintBase) {
  start("/bin/true", std::string(CS_SOURCE_DIR) + "/tests/data/printer_link/printer_3d.conf");
  if (HasFatalFailure()) return;
  const auto st = driver_->query();
  ASSERT_TRUE(st);
  ASSERT_EQ(st->three_d.print_base_supported,
            (std::vector<std::string>{"none", "brim", "raft", "skirt"}));
  auto print_base_at_printer = [&](const JobTicket& t) -> std::string {
    EXPECT_TRUE(driver_->validate(t));
    const int job_id = driver_->submit(t).value_or(0);
    EXPECT_GT(job_id, 0);
    EXPECT_EQ(wait_final(job_id).phase, JobPhase::kCompleted);
    ipp_t* job = job_attributes_at_printer(peer_->port(), job_id);
    if (!job) return "(no job attributes)";
    const char* base =
        ippGetString(ippFindAttribute(job, "print-base", IPP_TAG_KEYWORD), 0, nullptr);
    const std::string out = base ? base : "(not sent)";
    ippDelete(job);
    return out;
  };
  JobTicket stands = ticket();
  EXPECT_EQ(stands.print_base, "brim");  // the kiosk's default
  EXPECT_FALSE(stands.toy_has_plinth);
  EXPECT_EQ(print_base_at_printer(stands), "brim");
  JobTicket plinth = ticket();
  plinth.toy_has_plinth = true;
  EXPECT_EQ(print_base_at_printer(plinth), "none");
  plinth.print_base = "raft";  // whatever the kiosk would have chosen
  EXPECT_EQ(print_base_at_printer(plinth), "none");
  EXPECT_EQ(peer_->documents().size(), 3u);
}

// A printer without PWG 5100.21 attributes (plain ippeveprinter) gets none of them.
TEST_F(IppOverUsb, PlainPrinterGetsNo3dJobTemplate) {
  const auto st = driver_->query();
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->three_d.materials_ready.empty());
  EXPECT_FALSE(st->three_d.accepts("materials-col"));
  const auto job_id = driver_->submit(ticket());
  ASSERT_TRUE(job_id);
  ipp_t* job = job_attributes_at_printer(peer_->port(), *job_id);
  ASSERT_NE(job, nullptr);
  EXPECT_EQ(ippFindAttribute(job, "materials-col", IPP_TAG_ZERO), nullptr);
  EXPECT_EQ(ippFindAttribute(job, "print-supports", IPP_TAG_ZERO), nullptr);
  ippDelete(job);
}

TEST(Sha256, MatchesKnownVector) {
  const std::string dir = cs::testing::make_temp_dir("sha");
  std::ofstream(dir + "/abc", std::ios::binary) << "abc";
  EXPECT_EQ(sha256_file(dir + "/abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_file(dir + "/missing"), "");
  cs::testing::remove_tree(dir);
}

}  // namespace
