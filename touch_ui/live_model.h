// The live 3D view's modeller (issue #5): models one part of the annotations (cs_pipeline's
// PartModeler, paper 4.2) on a worker thread, off the render thread.
//
// In: requests (annotations in image px + the part to model), from any thread, never blocking
// beyond a short lock. Out: the latest finished mesh (drawing frame, pixels) with the
// generation number of its request. Latest request wins: a new request replaces a queued one
// that has not started, and a result whose request has been superseded by the time it is done
// is dropped (not delivered). One worker; the destructor stops it (after the model in
// progress, bounded by one part's modelling time).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <semaphore>
#include <string>
#include <thread>

#include "pipeline/core/mesh.h"
#include "pipeline/io/annotations.h"
#include "pipeline/modeling/model_part.h"

namespace cs::ui {

struct LiveModelResult {
  uint64_t generation = 0;  // of the request it answers
  int part = -1;
  bool ok = false;
  std::string error;  // when !ok (outline missing or unmodellable)
  TriMesh mesh;       // drawing frame
};

// Faster than the build's defaults: the live view needs a shape in a fraction of a second.
ModelPartOptions live_model_options();

// The PartInput of part `index` (drawing frame), as build_creature reads it, for a live view:
// explicit symmetry as given, "auto" and absent as the drawing plane (the live view does not
// estimate or inherit), pivot at the junction with the parent when attached. nullopt when the
// part has fewer than 3 outline points.
std::optional<PartInput> live_part_input(const Annotations& annotations, int index);

class LiveModel {
 public:
  explicit LiveModel(const ModelPartOptions& options = live_model_options());
  ~LiveModel();
  LiveModel(const LiveModel&) = delete;
  LiveModel& operator=(const LiveModel&) = delete;

  // Queues a model of part `part`; returns the request's generation (1, 2, ...).
  uint64_t request(const Annotations& annotations, int part);
  // The newest delivered result not taken yet, or nullopt. Never blocks on modelling.
  std::optional<LiveModelResult> take_result();
  uint64_t latest_request() const;
  uint64_t latest_delivered() const;  // generation of the newest delivered result, 0 if none
  bool idle() const;                  // nothing queued or running
  // For tests and shutdown paths: waits until idle or the timeout passes; true when idle.
  bool wait_idle(std::chrono::milliseconds timeout) const;
  int models_run() const;  // how many requests the worker actually modelled

 private:
  struct Request {
    uint64_t generation = 0;
    Annotations annotations;
    int part = -1;
  };
  void run();

  ModelPartOptions options_;
  mutable std::mutex mutex_;
  // Wakes the worker. A semaphore, not a condition variable: glibc's pthread_cond_signal can
  // wait for an earlier-woken waiter to be scheduled, which on a busy CPU blocked request() for
  // 5-25 ms; a semaphore's release never waits.
  std::counting_semaphore<1 << 20> wake_{0};
  mutable std::condition_variable idle_cv_;
  std::optional<Request> queued_;
  bool running_ = false, stop_ = false, started_ = false;
  uint64_t next_generation_ = 0;
  std::optional<LiveModelResult> result_;
  uint64_t delivered_ = 0;
  int models_run_ = 0;
  std::thread worker_;
};

}  // namespace cs::ui
