// Printer link timings: descriptor validation, one job's queue transactions (WAL,
// synchronous=FULL: one fsync'd transaction per state change) and a whole IPP job (Print-Job
// of a 1 MiB model, then Get-Job-Attributes to completion) over the fake USB device and the
// AF_UNIX bridge to ippeveprinter.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::printer;

static void BM_ParseAndValidateDescriptor(benchmark::State& state) {
  const auto raw = ipp_usb_config_descriptor();
  for (auto _ : state) {
    const auto config = parse_config_descriptor(raw);
    benchmark::DoNotOptimize(find_ipp_usb_interfaces(*config, nullptr));
  }
}
BENCHMARK(BM_ParseAndValidateDescriptor);

static void BM_QueueJobLifecycle(benchmark::State& state) {
  const std::string dir = cs::testing::make_temp_dir("bench-queue");
  std::ofstream(dir + "/m.3mf", std::ios::binary) << std::string(100000, 'm');
  auto opened = JobQueue::open(dir + "/jobs.sqlite");
  if (!opened) {
    state.SkipWithError(opened.error().message.c_str());
    return;
  }
  std::unique_ptr<JobQueue> queue = std::move(opened).value();
  int64_t n = 0;
  for (auto _ : state) {
    const auto queued = queue->enqueue(std::to_string(n++), "AAA-AAA", dir + "/m.3mf");
    for (JobState s : {JobState::kSending, JobState::kSent, JobState::kPrinting, JobState::kDone})
      (void)queue->transition(queued.value_or(Enqueued{}).job_id, s);
  }
  state.SetLabel("enqueue (hash 100 kB) + 4 transitions");
  queue.reset();
  cs::testing::remove_tree(dir);
}
BENCHMARK(BM_QueueJobLifecycle)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_PrintJobOverFakeUsb(benchmark::State& state) {
  cs::testing::IppTestPrinter peer;
  if (!peer.running()) {
    state.SkipWithError(peer.error().c_str());
    return;
  }
  const std::string dir = cs::testing::make_temp_dir("bench-usb");
  const std::size_t size = static_cast<std::size_t>(state.range(0));
  std::string data(size, '\0');
  std::mt19937 rng(1);
  for (auto& c : data) c = static_cast<char>(rng());
  std::ofstream(dir + "/creature.3mf", std::ios::binary) << data;
  auto printer = std::make_shared<FakePrinter>("127.0.0.1", peer.port());
  auto backend = std::make_shared<FakeUsbBackend>();
  backend->add_printer(printer);
  auto port = std::make_shared<UsbPrinterPort>(backend, dir);
  auto driver = make_ipp_driver(port);
  JobTicket ticket;
  ticket.job_name = "bench";
  ticket.document_path = dir + "/creature.3mf";
  ticket.user = "bench";
  for (auto _ : state) {
    const auto job = driver->submit(ticket);
    if (!job) {
      state.SkipWithError(("Print-Job failed: " + job.error().message).c_str());
      break;
    }
    // ippeveprinter takes one job at a time (server-error-busy otherwise): track it to the end.
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const auto st = driver->job_status(*job);
      if (!st || st->phase == JobPhase::kCompleted || st->phase == JobPhase::kAborted) break;
    }
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
  driver.reset();
  port.reset();
  cs::testing::remove_tree(dir);
}
BENCHMARK(BM_PrintJobOverFakeUsb)->Arg(1 << 20)->Unit(benchmark::kMillisecond)->UseRealTime();
