// G-code streaming to the simulated Marlin printer behind the fake USB backend: every line
// arrives exactly once under resends, busy: and temperature chatter; a dropped link, a silent
// printer, a printer error and a resend storm each end in their documented state; pause,
// resume and cancel; and the whole job path through the spooler and the SQLite queue.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "printer_link/filament_driver.h"
#include "printer_link/marlin_streamer.h"
#include "printer_link/print_spooler.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "printer_link/sim/marlin_simulator.h"
#include "tests/printer_link/error_codes.h"

using namespace cs::printer;
using cs::testing::code_of;
using cs::testing::message_of;
using namespace std::chrono_literals;

namespace {

// A sliced-looking program: moves with extrusion and a few tool changes.
GcodeProgram make_program(int lines) {
  std::string text = "M104 S215\nM140 S60\nG28\nT0\n";
  for (int i = 0; i < lines; ++i) {
    if (i % 500 == 250) text += "T" + std::to_string((i / 500 + 1) % 3) + "\n";
    text += "G1 X" + std::to_string(10 + i % 97) + "." + std::to_string(i % 10) + " Y" +
            std::to_string(20 + i % 53) + " E" + std::to_string(i % 7) + ".0123 ; move " +
            std::to_string(i) + "\n";
  }
  text += "M104 S0\nM84\n";
  return parse_gcode(text);
}

struct Rig {
  explicit Rig(MarlinSimulatorOptions options = {}) : sim(options) {
    printer = std::make_shared<FakePrinter>("127.0.0.1", sim.port());
    backend = std::make_shared<FakeUsbBackend>();
    backend->add_printer(printer);
    sim.set_on_drop([p = printer] { p->unplug(); });
  }
  std::unique_ptr<UsbDevice> open() {
    auto ids = backend->enumerate();
    if (ids.empty()) return nullptr;
    auto opened = backend->open(ids[0]);
    return opened ? std::move(opened).value() : nullptr;
  }
  MarlinSimulator sim;
  std::shared_ptr<FakePrinter> printer;
  std::shared_ptr<FakeUsbBackend> backend;
};

MarlinStreamOptions fast_options() {
  MarlinStreamOptions o;
  o.window = 4;
  o.handshake_timeout = 2000ms;
  o.response_timeout = 300ms;
  return o;
}

}  // namespace

TEST(MarlinStream, WholeJobArrivesInOrderExactlyOnce) {
  Rig rig;
  ASSERT_GT(rig.sim.port(), 0);
  auto device = rig.open();
  ASSERT_TRUE(device);
  const GcodeProgram program = make_program(1500);
  MarlinStreamer streamer(fast_options());
  const StreamProgress p = streamer.run(*device, program);
  EXPECT_EQ(p.state, StreamState::kDone) << p.message;
  EXPECT_EQ(p.acked_lines, p.total_lines);
  EXPECT_EQ(rig.sim.executed(), program.commands);
  EXPECT_EQ(rig.sim.overflows(), 0);
  EXPECT_LE(rig.sim.max_in_flight(), 4);
  EXPECT_EQ(p.max_in_flight, 4);  // the window is used, not just one line at a time
  EXPECT_EQ(p.resends, 0);
}

TEST(MarlinStream, ResendsBusyAndTemperaturesLoseNothing) {
  MarlinSimulatorOptions sim;
  sim.resend_rate = 0.05;
  sim.seed = 7;
  sim.busy_every = 300;
  sim.busy_duration = 40ms;
  sim.busy_interval = 10ms;
  sim.temperature_interval = 20ms;
  Rig rig(sim);
  auto device = rig.open();
  ASSERT_TRUE(device);
  const GcodeProgram program = make_program(1500);
  MarlinStreamer streamer(fast_options());
  const StreamProgress p = streamer.run(*device, program);
  ASSERT_EQ(p.state, StreamState::kDone) << p.message;
  EXPECT_EQ(rig.sim.executed(), program.commands);  // none lost, none repeated
  EXPECT_GT(rig.sim.checksum_errors_seen(), 30);
  EXPECT_GT(rig.sim.out_of_order_seen(), 0);             // lines already in flight behind a bad one
  EXPECT_EQ(p.resends, rig.sim.checksum_errors_seen());  // one rewind per bad line, no more
  EXPECT_GT(p.busy_reports, 0);
  EXPECT_GT(p.temperature_reports, 0);
  ASSERT_TRUE(p.temperature);
  EXPECT_DOUBLE_EQ(p.temperature->hotend_target, 215.0);
  EXPECT_EQ(rig.sim.overflows(), 0);
}

TEST(MarlinStream, DroppedLinkInterruptsAndNeverResumes) {
  MarlinSimulatorOptions sim;
  sim.drop_link_at_line = 400;
  Rig rig(sim);
  auto device = rig.open();
  ASSERT_TRUE(device);
  const GcodeProgram program = make_program(1000);
  MarlinStreamer streamer(fast_options());
  const StreamProgress p = streamer.run(*device, program);
  EXPECT_EQ(p.state, StreamState::kInterrupted);
  EXPECT_NE(p.message.find("USB link lost"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("not resumed"), std::string::npos);
  const auto executed = rig.sim.executed();
  ASSERT_EQ(executed.size(), 400u);  // line 400 was the last the printer took
  EXPECT_TRUE(std::equal(executed.begin(), executed.end(), program.commands.begin()));
  EXPECT_FALSE(rig.printer->plugged());
}

TEST(MarlinStream, SilentPrinterTimesOutAsInterrupted) {
  MarlinSimulatorOptions sim;
  sim.silent_from_line = 200;
  Rig rig(sim);
  auto device = rig.open();
  const GcodeProgram program = make_program(600);
  MarlinStreamer streamer(fast_options());
  const auto start = std::chrono::steady_clock::now();
  const StreamProgress p = streamer.run(*device, program);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(p.state, StreamState::kInterrupted);
  EXPECT_NE(p.message.find("stopped answering"), std::string::npos) << p.message;
  EXPECT_EQ(p.acked_lines, 199);  // line 200 executed but never acknowledged
  EXPECT_GE(took, 600ms);         // one probe period, then the give-up period
  EXPECT_LT(took, 5s);
}

TEST(MarlinStream, PrinterErrorFailsTheJob) {
  MarlinSimulatorOptions sim;
  sim.fatal_error_at_line = 50;
  Rig rig(sim);
  auto device = rig.open();
  MarlinStreamer streamer(fast_options());
  const StreamProgress p = streamer.run(*device, make_program(300));
  EXPECT_EQ(p.state, StreamState::kFailed);
  EXPECT_NE(p.message.find("kill() called"), std::string::npos) << p.message;
  EXPECT_EQ(rig.sim.executed().size(), 49u);
}

TEST(MarlinStream, ResendStormGivesUp) {
  MarlinSimulatorOptions sim;
  sim.resend_rate = 0.95;
  Rig rig(sim);
  auto device = rig.open();
  MarlinStreamOptions o = fast_options();
  o.max_resends_per_line = 3;
  MarlinStreamer streamer(o);
  const StreamProgress p = streamer.run(*device, make_program(300));
  EXPECT_EQ(p.state, StreamState::kInterrupted);
  EXPECT_NE(p.message.find("too noisy"), std::string::npos) << p.message;
}

TEST(MarlinStream, NoPrinterBehindTheLink) {
  // The fake device's peer port is closed: nothing reaches a printer.
  int closed_port;
  {
    MarlinSimulator gone;
    closed_port = gone.port();
  }
  auto printer = std::make_shared<FakePrinter>("127.0.0.1", closed_port);
  FakeUsbBackend backend;
  backend.add_printer(printer);
  auto opened = backend.open(backend.enumerate().at(0));
  ASSERT_TRUE(opened);
  std::unique_ptr<UsbDevice> device = std::move(opened).value();
  MarlinStreamer streamer(fast_options());
  const StreamProgress p = streamer.run(*device, make_program(10));
  EXPECT_EQ(p.state, StreamState::kNoPrinter) << p.message;
}

TEST(MarlinStream, PauseHoldsAndResumeFinishes) {
  Rig rig;
  auto device = rig.open();
  const GcodeProgram program = make_program(3000);
  MarlinStreamer streamer(fast_options());
  StreamProgress result;
  std::thread t([&] { result = streamer.run(*device, program); });
  while (streamer.progress().acked_lines < 300) std::this_thread::sleep_for(1ms);
  streamer.pause();
  while (streamer.progress().state != StreamState::kPaused) std::this_thread::sleep_for(1ms);
  const long acked_at_pause = streamer.progress().acked_lines;
  std::this_thread::sleep_for(200ms);
  // Only the lines already in flight (at most the window) may still run.
  EXPECT_LE(static_cast<long>(rig.sim.executed().size()), acked_at_pause + 4);
  EXPECT_LE(streamer.progress().acked_lines, acked_at_pause + 4);
  EXPECT_EQ(streamer.progress().state, StreamState::kPaused);
  streamer.resume();
  t.join();
  EXPECT_EQ(result.state, StreamState::kDone) << result.message;
  EXPECT_EQ(rig.sim.executed(), program.commands);
}

TEST(MarlinStream, CancelSendsTheCancelSequence) {
  Rig rig;
  auto device = rig.open();
  const GcodeProgram program = make_program(3000);
  MarlinStreamOptions o = fast_options();
  MarlinStreamer streamer(o);
  StreamProgress result;
  std::thread t([&] { result = streamer.run(*device, program); });
  while (streamer.progress().acked_lines < 200) std::this_thread::sleep_for(1ms);
  streamer.cancel();
  t.join();
  EXPECT_EQ(result.state, StreamState::kCancelled) << result.message;
  const auto executed = rig.sim.executed();
  ASSERT_GT(executed.size(), o.cancel_sequence.size());
  const std::size_t printed = executed.size() - o.cancel_sequence.size();
  EXPECT_LT(printed, program.commands.size());
  EXPECT_TRUE(std::equal(executed.begin(), executed.begin() + printed, program.commands.begin()));
  EXPECT_TRUE(std::equal(executed.begin() + printed, executed.end(), o.cancel_sequence.begin()));
}

// The job path: queue -> spooler -> filament driver -> fake USB -> simulated Marlin.
namespace {
struct QueueRig {
  QueueRig() {
    dir = std::filesystem::temp_directory_path() /
          ("cs_marlin_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    if (auto opened = JobQueue::open((dir / "jobs.db").string())) queue = std::move(opened).value();
    gcode = (dir / "job.gcode").string();
    std::ofstream out(gcode);
    for (const std::string& c : make_program(800).commands) out << c << "\n";
  }
  ~QueueRig() { std::filesystem::remove_all(dir); }
  std::filesystem::path dir;
  std::unique_ptr<JobQueue> queue;
  std::string gcode;
};

// The filament driver on `backend` with the fast stream options of these tests.
auto fast_filament_driver(std::shared_ptr<UsbBackend> backend) {
  FilamentDriverOptions options;
  options.stream = fast_options();
  return make_filament_driver(std::move(backend), options);
}

JobState run_spooler(PrintSpooler& spooler, JobQueue& queue, int64_t id,
                     std::function<void()> midway = {}) {
  for (int i = 0; i < 20000; ++i) {
    spooler.step();
    const auto job = queue.get(id);
    if (job && job_state_final(job->state)) return job->state;
    if (job && job->state == JobState::kInterrupted) return job->state;
    if (midway && job && job->state == JobState::kPrinting) {
      midway();
      midway = {};
    }
    std::this_thread::sleep_for(1ms);
  }
  return queue.get(id)->state;
}
}  // namespace

TEST(FilamentDriver, JobEndsDoneThroughSpooler) {
  QueueRig q;
  ASSERT_TRUE(q.queue);
  Rig rig;
  auto driver = fast_filament_driver(rig.backend);
  PrintSpooler spooler(*q.queue, *driver);
  const auto r = q.queue->enqueue("s1", "CLAIM-1", q.gcode);
  ASSERT_TRUE(r) << message_of(r);
  EXPECT_EQ(run_spooler(spooler, *q.queue, r->job_id), JobState::kDone);
  const auto sent = load_gcode_file(q.gcode);
  ASSERT_TRUE(sent) << sent.error();
  EXPECT_EQ(rig.sim.executed(), sent->commands);
}

TEST(FilamentDriver, LostLinkMidPrintIsInterrupted) {
  QueueRig q;
  MarlinSimulatorOptions sim;
  sim.drop_link_at_line = 300;
  Rig rig(sim);
  auto driver = fast_filament_driver(rig.backend);
  PrintSpooler spooler(*q.queue, *driver);
  const auto r = q.queue->enqueue("s1", "CLAIM-2", q.gcode);
  ASSERT_TRUE(r) << message_of(r);
  EXPECT_EQ(run_spooler(spooler, *q.queue, r->job_id), JobState::kInterrupted);
  EXPECT_NE(q.queue->get(r->job_id)->message.find("USB link lost"), std::string::npos)
      << q.queue->get(r->job_id)->message;
  // Never resumed: more steps leave it interrupted and send nothing.
  const std::size_t executed = rig.sim.executed().size();
  for (int i = 0; i < 20; ++i) spooler.step();
  EXPECT_EQ(q.queue->get(r->job_id)->state, JobState::kInterrupted);
  EXPECT_EQ(rig.sim.executed().size(), executed);
}

TEST(FilamentDriver, StaffCancelRunsCancelSequence) {
  QueueRig q;
  Rig rig;
  auto driver = fast_filament_driver(rig.backend);
  PrintSpooler spooler(*q.queue, *driver);
  const auto r = q.queue->enqueue("s1", "CLAIM-3", q.gcode);
  ASSERT_TRUE(r) << message_of(r);
  const JobState end = run_spooler(spooler, *q.queue, r->job_id, [&] {
    const auto c = spooler.cancel(r->job_id);
    EXPECT_TRUE(c) << message_of(c);
  });
  EXPECT_EQ(end, JobState::kCancelled);
  const auto executed = rig.sim.executed();
  ASSERT_GE(executed.size(), fast_options().cancel_sequence.size());
  EXPECT_EQ(executed.back(), fast_options().cancel_sequence.back());
}

TEST(FilamentDriver, NoPrinterLeavesJobQueued) {
  QueueRig q;
  auto driver = fast_filament_driver(std::make_shared<FakeUsbBackend>());
  PrintSpooler spooler(*q.queue, *driver);
  const auto r = q.queue->enqueue("s1", "CLAIM-4", q.gcode);
  ASSERT_TRUE(r) << message_of(r);
  EXPECT_EQ(spooler.step(), PrintSpooler::Step::kWaitingForPrinter);
  EXPECT_EQ(q.queue->get(r->job_id)->state, JobState::kQueued);
  JobTicket ticket;
  ticket.job_name = "CLAIM-4";
  ticket.document_path = (q.dir / "creature.3mf").string();
  EXPECT_EQ(code_of(driver->validate(ticket)), DriverErrc::kUnsupported);
}

// The fake printer with the descriptors of a real serial board: listed as a CDC-ACM port
// (control interface 0, data interface 1), and the driver streams to it.
TEST(FilamentDriver, FindsTheCdcAcmPortOfASerialBoard) {
  QueueRig q;
  ASSERT_TRUE(q.queue);
  Rig rig;
  rig.printer->set_descriptors(cdc_acm_config_descriptor());
  const auto ids = rig.backend->enumerate();
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(ids[0].kind, UsbInterfaceKind::kCdcAcm);
  EXPECT_EQ(ids[0].control_interface, 0);
  EXPECT_EQ(ids[0].interface.number, 1);
  EXPECT_EQ(cdc_acm_port_of(ids[0]).control_interface, 0);
  auto driver = fast_filament_driver(rig.backend);
  PrintSpooler spooler(*q.queue, *driver);
  const auto r = q.queue->enqueue("s1", "CLAIM-1", q.gcode);
  ASSERT_TRUE(r) << message_of(r);
  EXPECT_EQ(run_spooler(spooler, *q.queue, r->job_id), JobState::kDone);
  EXPECT_EQ(rig.sim.executed().size(), make_program(800).commands.size());
}
