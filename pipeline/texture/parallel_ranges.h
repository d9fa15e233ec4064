// Index-parallel loops for inpainting's embarrassingly parallel phases (discs, feature updates,
// voting). Work is handed out in fixed chunks of indices; callers write results per index (or per
// disjoint output region), so what they compute does not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace cs {

// 0 -> the hardware's thread count; at least 1.
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Calls fn(begin, end, worker) for chunks [begin, end) of [0, count), chunk by chunk, on
// `threads` workers (the calling thread is worker 0). An exception from fn is rethrown here.
template <typename Fn>
void parallel_ranges(int count, int threads, int chunk, Fn&& fn) {
  if (count <= 0) return;
  chunk = std::max(1, chunk);
  threads = std::clamp(threads, 1, (count + chunk - 1) / chunk);
  if (threads == 1) {
    fn(0, count, 0);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto work = [&](int worker) {
    try {
      for (int begin = next.fetch_add(chunk); begin < count; begin = next.fetch_add(chunk))
        fn(begin, std::min(count, begin + chunk), worker);
    } catch (...) {
      errors[static_cast<size_t>(worker)] = std::current_exception();
      next = count;
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace cs
