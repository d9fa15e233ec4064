// Two independent pieces of work on two threads, for the modeller's independent steps: the base
// shape's inflation beside the solver's set-up, and the factorisations of the two Eq. 2 systems.
// The calling thread runs the first; a worker thread is offered the second, and if the worker
// has not picked it up by the time the first is done, the calling thread runs it itself.
// A worker only pays off on an idle core: on a loaded machine it is preempted mid-way and the
// caller waits for its next time slice (a 2,000-vertex build took 80-100 ms instead of 56-76 ms
// serially at load 5 on 2 cores). So the worker is started only when fewer threads are runnable
// than there are cores at that moment (/proc/loadavg; Concurrency::kAlways skips the check);
// otherwise, with Concurrency::kSerial, or when no thread can be started, both run here one after
// the other. The two pieces share no mutable state, so the results are the same either way. An
// exception from either is rethrown here.
#pragma once

#include <atomic>
#include <cstdio>
#include <exception>
#include <thread>

namespace cs {

enum class Concurrency {
  kSerial,        // both on the calling thread
  kWhenCoreIdle,  // a worker thread when a core is idle at that moment
  kAlways,        // a worker thread whenever one can be started
};

// Whether a core is idle now: the kernel's count of runnable threads (ours included) is below
// the core count. True where /proc/loadavg cannot be read.
inline bool idle_core_available() {
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores < 2) return false;
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return true;
  double l1 = 0, l5 = 0, l15 = 0;
  unsigned running = 0, total = 0;
  const int read = std::fscanf(f, "%lf %lf %lf %u/%u", &l1, &l5, &l15, &running, &total);
  std::fclose(f);
  return read != 5 || running < cores;
}

template <typename First, typename Second>
void run_concurrently(Concurrency mode, First&& first, Second&& second) {
  if (mode == Concurrency::kSerial ||
      (mode == Concurrency::kWhenCoreIdle && !idle_core_available())) {
    first();
    second();
    return;
  }
  std::atomic<bool> claimed{false};
  std::exception_ptr second_error;
  auto run_second = [&] {
    if (claimed.exchange(true)) return;  // the other thread has it
    try {
      second();
    } catch (...) {
      second_error = std::current_exception();
    }
  };
  std::thread worker;
  try {
    worker = std::thread(run_second);
  } catch (...) {  // no thread available (system_error, or bad_alloc under RLIMIT_AS): run it here
  }
  std::exception_ptr first_error;
  try {
    first();
  } catch (...) {
    first_error = std::current_exception();
  }
  run_second();
  if (worker.joinable()) worker.join();
  if (first_error) std::rethrow_exception(first_error);
  if (second_error) std::rethrow_exception(second_error);
}

}  // namespace cs
