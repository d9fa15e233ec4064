// The spooler drives queued jobs through the IPP driver over the fake USB device to a real
// ippeveprinter, with faults: unplug before/during/after the send, busy and failing printer,
// staff cancel, and SIGKILL of the sending process at every job state.
#include <cups/cups.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "printer_link/print_spooler.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::printer;
using namespace std::chrono_literals;
using cs::testing::read_file;

namespace {

struct Link {
  std::shared_ptr<FakePrinter> printer;
  std::shared_ptr<UsbPrinterPort> port;
  std::unique_ptr<PrinterDriver> driver;
};

Link make_link(int peer_port, const std::string& socket_dir) {
  Link link;
  link.printer = std::make_shared<FakePrinter>("127.0.0.1", peer_port);
  auto backend = std::make_shared<FakeUsbBackend>();
  backend->add_printer(link.printer);
  UsbHttpBridge::Options opts;
  opts.write_deadline = 3000ms;
  link.port = std::make_shared<UsbPrinterPort>(backend, socket_dir, "", opts);
  link.driver = make_ipp_driver(link.port, {5000ms});
  return link;
}

class SpoolerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = cs::testing::make_temp_dir("spool");
    model_ = work_ + "/creature.3mf";
    std::mt19937 rng(7);
    std::string data(300 * 1024, '\0');
    for (auto& c : data) c = static_cast<char>(rng());
    std::ofstream(model_, std::ios::binary) << data;
  }
  void TearDown() override {
    spooler_.reset();
    link_ = {};
    queue_.reset();
    peer_.reset();
    cs::testing::remove_tree(work_);
  }
  // Starts the printer with a per-job command; "" = /bin/true, else a shell script body;
  // `attributes`: an ippeveprinter -a file (a PWG 5100.21 3D printer), "" = a plain one.
  void start(const std::string& script_body = "", const std::string& attributes = "") {
    std::string command = "/bin/true";
    if (!script_body.empty()) {
      command = work_ + "/job.sh";
      std::ofstream(command) << "#!/bin/sh\n" << script_body << "\n";
      std::filesystem::permissions(command, std::filesystem::perms::owner_all);
    }
    peer_ = std::make_unique<IppTestPrinterHolder::element_type>(command, attributes);
    ASSERT_TRUE(peer_->running()) << peer_->error();
    open_queue();
    link_ = make_link(peer_->port(), work_);
    spooler_ = std::make_unique<PrintSpooler>(*queue_, *link_.driver, PrintSpooler::Options{20});
  }
  void open_queue() {
    auto opened = JobQueue::open(work_ + "/jobs.sqlite");
    ASSERT_TRUE(opened) << opened.error().message;
    queue_ = std::move(opened).value();
  }
  // Steps until the job is final or interrupted (bounded); returns its state.
  JobState run_until_settled(int64_t id, int max_steps = 400) {
    for (int i = 0; i < max_steps; ++i) {
      const JobState s = queue_->get(id)->state;
      if (job_state_final(s) || s == JobState::kInterrupted) return s;
      spooler_->step();
      std::this_thread::sleep_for(20ms);
    }
    return queue_->get(id)->state;
  }
  int complete_copies() const {
    int n = 0;
    const std::string want = read_file(model_);
    for (const auto& doc : peer_->documents()) n += read_file(doc) == want;
    return n;
  }
  int64_t enqueue(const std::string& session = "session-1") {
    const auto r = queue_->enqueue(session, "K7Q-4M2", model_);
    EXPECT_TRUE(r && !r->duplicate) << (r ? "a duplicate" : r.error().message);
    return r.value_or(Enqueued{}).job_id;
  }

  using IppTestPrinterHolder = std::unique_ptr<cs::testing::IppTestPrinter>;
  IppTestPrinterHolder peer_;
  std::string work_, model_;
  std::unique_ptr<JobQueue> queue_;
  Link link_;
  std::unique_ptr<PrintSpooler> spooler_;
};

TEST_F(SpoolerTest, QueuedJobPrintsOnceByteIdentical) {
  start();
  const int64_t id = enqueue();
  EXPECT_EQ(run_until_settled(id), JobState::kDone);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(spooler_->step(), PrintSpooler::Step::kIdle);
  ASSERT_EQ(peer_->documents().size(), 1u);
  EXPECT_EQ(complete_copies(), 1);
  EXPECT_GT(queue_->get(id)->printer_job_id, 0);
}

// print-base as the printer (ippeveprinter) recorded it for its job `job_id`, over plain TCP.
std::string print_base_at_printer(int port, int job_id) {
  ipp_t* response = cs::testing::job_attributes_at_printer(port, job_id);
  if (!response) return "(no job attributes)";
  const char* base =
      ippGetString(ippFindAttribute(response, "print-base", IPP_TAG_KEYWORD), 0, nullptr);
  const std::string out = base ? base : "(not sent)";
  ippDelete(response);
  return out;
}

// The job's toy checks reach the print ticket: a toy that the build stood on a plinth is sent
// with print-base none, one that stands on its own feet with the kiosk's brim.
TEST_F(SpoolerTest, AJobWhoseToyHasAPlinthIsSentWithoutAPrintBase) {
  start("", std::string(CS_SOURCE_DIR) + "/tests/data/printer_link/printer_3d.conf");
  if (HasFatalFailure()) return;
  const int64_t feet = enqueue("session-feet");
  ToyChecks stands;
  stands.tipping_angle_deg = 21;
  ASSERT_TRUE(queue_->set_toy_checks(feet, stands));
  EXPECT_EQ(run_until_settled(feet), JobState::kDone);
  const int64_t plinth = enqueue("session-plinth");
  ToyChecks on_plinth;
  on_plinth.tipping_angle_deg = 12;
  on_plinth.plinth = true;
  ASSERT_TRUE(queue_->set_toy_checks(plinth, on_plinth));
  EXPECT_EQ(run_until_settled(plinth), JobState::kDone);
  EXPECT_EQ(print_base_at_printer(peer_->port(), queue_->get(feet)->printer_job_id), "brim");
  EXPECT_EQ(print_base_at_printer(peer_->port(), queue_->get(plinth)->printer_job_id), "none");
  EXPECT_EQ(complete_copies(), 2);
}

TEST_F(SpoolerTest, UnplugBeforeSendKeepsTheJobQueued) {
  start();
  const int64_t id = enqueue();
  link_.printer->unplug();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(spooler_->step(), PrintSpooler::Step::kWaitingForPrinter);
  EXPECT_EQ(queue_->get(id)->state, JobState::kQueued);
  EXPECT_NE(spooler_->staff_message().find("not reachable"), std::string::npos);
  link_.printer->plug();
  EXPECT_EQ(run_until_settled(id), JobState::kDone);
  EXPECT_EQ(complete_copies(), 1);
}

TEST_F(SpoolerTest, UnplugDuringSendInterruptsAndIsNeverResent) {
  start();
  const int64_t id = enqueue();
  link_.printer->unplug_at_out_byte(150 * 1024);
  EXPECT_EQ(run_until_settled(id), JobState::kInterrupted);
  link_.printer->plug();
  for (int i = 0; i < 5; ++i) spooler_->step();
  EXPECT_EQ(queue_->get(id)->state, JobState::kInterrupted);
  EXPECT_EQ(complete_copies(), 0);
  // Staff checked the printer and ask for a reprint.
  const auto again = queue_->reprint(id);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(run_until_settled(*again), JobState::kDone);
  EXPECT_EQ(complete_copies(), 1);
}

TEST_F(SpoolerTest, UnplugWhilePrintingKeepsTrackingAfterReplug) {
  start("sleep 1");
  const int64_t id = enqueue();
  for (int i = 0; i < 100 && queue_->get(id)->state != JobState::kPrinting; ++i) {
    spooler_->step();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(queue_->get(id)->state, JobState::kPrinting);
  link_.printer->unplug();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(spooler_->step(), PrintSpooler::Step::kTracking);
  EXPECT_EQ(queue_->get(id)->state, JobState::kPrinting);
  link_.printer->plug();
  EXPECT_EQ(run_until_settled(id), JobState::kDone);
  EXPECT_EQ(complete_copies(), 1);
}

TEST_F(SpoolerTest, OutOfMaterialFailsTheJobWithAStaffMessage) {
  start("echo 'STATE: +media-empty-error' >&2\nexit 1");
  const int64_t id = enqueue();
  EXPECT_EQ(run_until_settled(id), JobState::kFailed);
  EXPECT_NE(queue_->get(id)->message.find("Out of material"), std::string::npos)
      << queue_->get(id)->message;
  EXPECT_EQ(spooler_->condition(), PrinterCondition::kOutOfMaterial);
}

TEST_F(SpoolerTest, BusyPrinterMakesTheJobWait) {
  start("sleep 1");
  // Someone else's job keeps the printer busy.
  JobTicket other_ticket;
  other_ticket.job_name = "other";
  other_ticket.document_path = model_;
  other_ticket.user = "staff";
  ASSERT_TRUE(link_.driver->submit(other_ticket));
  const int64_t id = enqueue();
  bool waited = false;
  for (int i = 0; i < 20 && !waited; ++i) {
    waited = spooler_->step() == PrintSpooler::Step::kWaitingForPrinter &&
             spooler_->condition() == PrinterCondition::kBusy;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(waited);
  EXPECT_EQ(queue_->get(id)->state, JobState::kQueued);
  EXPECT_EQ(run_until_settled(id), JobState::kDone);
}

TEST_F(SpoolerTest, StaffCancelWhileSendingCancelsTheUsbTransfersAndNeverPrints) {
  start();
  link_.printer->set_write_delay(200ms);  // a slow link: each bulk OUT transfer takes 200 ms
  const int64_t id = enqueue();
  // What the kiosk's cancel thread does, with its own queue connection.
  auto opened = JobQueue::open(work_ + "/jobs.sqlite");
  ASSERT_TRUE(opened) << opened.error().message;
  const std::unique_ptr<JobQueue> staff = std::move(opened).value();
  std::atomic<bool> aborted{false};
  std::thread watcher([&] {
    for (int i = 0; i < 500 && !aborted; ++i) {
      if (staff->get(id)->state == JobState::kSending && link_.printer->bytes_out() > 0 &&
          !staff->get(id)->cancel_requested) {
        EXPECT_TRUE(staff->request_cancel(id));
      }
      aborted = PrintSpooler::abort_if_cancel_requested(*staff, *link_.driver);
      std::this_thread::sleep_for(10ms);
    }
  });
  const JobState end = run_until_settled(id);
  watcher.join();
  EXPECT_TRUE(aborted);
  EXPECT_EQ(end, JobState::kCancelled) << queue_->get(id)->message;
  EXPECT_NE(queue_->get(id)->message.find("while sending"), std::string::npos);
  EXPECT_LT(link_.printer->bytes_out(), read_file(model_).size());  // the rest never went
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(complete_copies(), 0);
  // The link is usable again afterwards: the next job prints.
  link_.printer->set_write_delay(0ms);
  const int64_t next = enqueue("session-2");
  EXPECT_EQ(run_until_settled(next), JobState::kDone);
  EXPECT_EQ(complete_copies(), 1);
}

TEST_F(SpoolerTest, StaffCancelRequestWhilePrintingIsCarriedOutByStep) {
  start("sleep 5");
  const int64_t id = enqueue();
  for (int i = 0; i < 300 && queue_->get(id)->state != JobState::kPrinting; ++i) {
    spooler_->step();
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(queue_->get(id)->state, JobState::kPrinting);
  auto staff = JobQueue::open(work_ + "/jobs.sqlite");  // another process's view
  ASSERT_TRUE(staff) << staff.error().message;
  ASSERT_TRUE((*staff)->request_cancel(id));
  EXPECT_EQ(spooler_->step(), PrintSpooler::Step::kFinished);
  EXPECT_EQ(queue_->get(id)->state, JobState::kCancelled);
  // The printer took the Cancel-Job: canceled, or stopping the job command to get there.
  const auto status = link_.driver->job_status(queue_->get(id)->printer_job_id);
  ASSERT_TRUE(status) << status.error().message;
  const bool stopping = std::find(status->reasons.begin(), status->reasons.end(),
                                  "processing-to-stop-point") != status->reasons.end();
  EXPECT_TRUE(status->phase == JobPhase::kCanceled || stopping) << to_string(status->phase);
}

TEST_F(SpoolerTest, StaffCancelWhilePrintingCancelsAtThePrinter) {
  start("sleep 3");
  const int64_t id = enqueue();
  for (int i = 0; i < 100 && queue_->get(id)->state != JobState::kPrinting; ++i) {
    spooler_->step();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(queue_->get(id)->state, JobState::kPrinting);
  ASSERT_TRUE(spooler_->cancel(id));
  EXPECT_EQ(queue_->get(id)->state, JobState::kCancelled);
  PrinterJobStatus st;
  for (int i = 0; i < 250; ++i) {  // ippeveprinter stops the job when its command returns
    const auto now = link_.driver->job_status(queue_->get(id)->printer_job_id);
    ASSERT_TRUE(now) << now.error().message;
    st = *now;
    if (st.phase == JobPhase::kCanceled) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(st.phase, JobPhase::kCanceled);
}

// SIGKILL of the sending process when the job reaches `target`, then a restart.
class SpoolerKillTest : public SpoolerTest, public ::testing::WithParamInterface<JobState> {};

TEST_P(SpoolerKillTest, RestartEndsInAKnownStateAndNeverPrintsTwice) {
  const JobState target = GetParam();
  start("sleep 1");
  const int64_t id = enqueue();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the "daemon": its own queue connection and printer link
    auto queue = JobQueue::open(work_ + "/jobs.sqlite");
    if (!queue) _exit(1);
    Link link = make_link(peer_->port(), work_ + "");
    link.printer->set_write_delay(60ms);  // a slow link: "sending" lasts a while
    PrintSpooler spooler(**queue, *link.driver);
    for (int i = 0; i < 400; ++i) {
      spooler.step();
      std::this_thread::sleep_for(150ms);
    }
    _exit(0);
  }
  bool reached = target == JobState::kQueued;
  for (int i = 0; i < 4000 && !reached; ++i) {
    reached = queue_->get(id)->state == target;
    if (!reached) std::this_thread::sleep_for(2ms);
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  ASSERT_TRUE(reached) << "never saw " << to_string(target) << ", last "
                       << to_string(queue_->get(id)->state);
  EXPECT_EQ(queue_->get(id)->state, target);  // the kill came while it was there
  // Restart: a new process opens the same database.
  queue_.reset();
  open_queue();
  spooler_ = std::make_unique<PrintSpooler>(*queue_, *link_.driver, PrintSpooler::Options{20});
  queue_->recover_after_restart();
  const JobState settled = run_until_settled(id);
  if (target == JobState::kSending) {
    EXPECT_EQ(settled, JobState::kInterrupted);  // maybe half-sent: staff decide
    EXPECT_EQ(complete_copies(), 0);
    const auto again = queue_->reprint(id);
    ASSERT_TRUE(again);
    EXPECT_EQ(run_until_settled(*again), JobState::kDone);
  } else {
    EXPECT_EQ(settled, JobState::kDone);
  }
  for (int i = 0; i < 3; ++i) spooler_->step();
  EXPECT_EQ(complete_copies(), 1);  // exactly one toy, whatever the kill hit
}

INSTANTIATE_TEST_SUITE_P(EveryState, SpoolerKillTest,
                         ::testing::Values(JobState::kQueued, JobState::kSending, JobState::kSent,
                                           JobState::kPrinting, JobState::kDone),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

}  // namespace
