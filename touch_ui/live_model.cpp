#include "touch_ui/live_model.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>

#include "pipeline/modeling/symmetry_plane.h"
#include "touch_ui/annotation_editor.h"

namespace cs::ui {
namespace {
constexpr int kWorkerNice = 10;
}  // namespace

ModelPartOptions live_model_options() {
  ModelPartOptions o;
  o.triangulation.target_triangles = 300;  // per side: a few tens of ms on the kiosk's CPU
  o.inflation.relaxation_iterations = 30;
  return o;
}

std::optional<PartInput> live_part_input(const Annotations& annotations, int index) {
  if (index < 0 || index >= static_cast<int>(annotations.parts.size())) return std::nullopt;
  const PartAnnotation& part = annotations.parts[static_cast<size_t>(index)];
  if (part.outline.size() < 3) return std::nullopt;
  const double H = annotations.height;
  auto frame = [H](const Point2& p) { return Eigen::Vector2d(p.x(), H - p.y()); };
  PartInput in;
  for (const Point2& p : part.outline) in.outline.push_back(frame(p));
  for (const LandmarkPair& lm : part.landmarks)
    in.landmarks.emplace_back(frame(lm.first), frame(lm.second));
  for (const Point2& p : part.midline) in.midline.push_back(frame(p));
  in.thickness = part.thickness;
  if (part.symmetry.kind == SymmetryAnnotation::Kind::kExplicit &&
      part.symmetry.direction.squaredNorm() > 0) {
    in.orientation.direction = drawing_direction(part.symmetry.direction);
    in.orientation.angle_rad = part.symmetry.angle_deg * M_PI / 180.0;
    if (index > 0) {
      const Point2 c = rotation_centre(annotations, index);
      in.pivot = Eigen::Vector3d(c.x(), H - c.y(), 0.0);
    }
  }
  return in;
}

LiveModel::LiveModel(const ModelPartOptions& options) : options_(options) {
  worker_ = std::thread([this] { run(); });
  // Returns once the worker waits for work, so that no request() meets it still starting up
  // (holding the lock while the scheduler has not run it yet).
  std::unique_lock<std::mutex> lock(mutex_);
  idle_cv_.wait(lock, [this] { return started_; });
}

LiveModel::~LiveModel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queued_.reset();
  }
  wake_.release();
  worker_.join();
}

uint64_t LiveModel::request(const Annotations& annotations, int part) {
  Request r;
  r.annotations = annotations;  // copied outside the lock
  r.part = part;
  uint64_t generation;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation = r.generation = ++next_generation_;
    queued_ = std::move(r);  // supersedes a queued request that has not started
  }
  wake_.release();
  return generation;
}

std::optional<LiveModelResult> LiveModel::take_result() {
  std::optional<LiveModelResult> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(result_);
  }
  return out;
}

uint64_t LiveModel::latest_request() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_generation_;
}
uint64_t LiveModel::latest_delivered() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return delivered_;
}
bool LiveModel::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !queued_ && !running_;
}
int LiveModel::models_run() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return models_run_;
}
bool LiveModel::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_cv_.wait_for(lock, timeout, [this] { return !queued_ && !running_; });
}

void LiveModel::run() {
  // Below the render thread: on a busy CPU the scheduler then keeps the caller running when
  // the worker wakes (Linux: per-thread nice; raising it needs no privilege).
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorkerNice);
  std::unique_lock<std::mutex> lock(mutex_);
  started_ = true;
  idle_cv_.notify_all();
  for (;;) {
    // One release per request: wake-ups for requests already superseded find nothing queued.
    while (!stop_ && !queued_) {
      lock.unlock();
      wake_.acquire();
      lock.lock();
    }
    if (stop_) break;
    Request r = std::move(*queued_);
    queued_.reset();
    running_ = true;
    lock.unlock();

    LiveModelResult result;
    result.generation = r.generation;
    result.part = r.part;
    if (const std::optional<PartInput> input = live_part_input(r.annotations, r.part)) {
      PartModeler modeler(options_);
      result.ok = modeler.build(*input);
      if (result.ok)
        result.mesh = modeler.model().mesh;
      else
        result.error = modeler.error();
    } else {
      result.error = "the part has no outline yet";
    }

    lock.lock();
    running_ = false;
    ++models_run_;
    if (r.generation == next_generation_) {  // otherwise superseded meanwhile: dropped
      result_ = std::move(result);
      delivered_ = r.generation;
    }
    if (!queued_) idle_cv_.notify_all();
  }
  idle_cv_.notify_all();
}

}  // namespace cs::ui
