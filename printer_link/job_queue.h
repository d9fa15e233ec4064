// The print job queue: one SQLite database in the daemon's state directory (WAL mode,
// synchronous=FULL), every state change one transaction, checked against the transition
// graph below. Jobs carry the SHA-256 of their model; (session, hash) is unique among
// original jobs, so a session's model is never queued twice by accident. Only staff reprint
// creates a second job for the same model.
//
//   queued -> sending -> sent -> printing -> done
//      |         |         |        |
//      |         |         +--------+--> failed | cancelled | interrupted
//      |         +--> queued (nothing reached the printer) | failed | interrupted | cancelled
//      +--> cancelled | failed
//   interrupted -> cancelled (staff dismiss); reprint = a new job
//
// `interrupted` means the printer may or may not have the job (connection lost mid-send,
// daemon killed while sending, printer forgot the job): never resent automatically.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/expected.h"

struct sqlite3;

namespace cs::printer {

enum class JobState {
  kQueued,
  kSending,
  kSent,
  kPrinting,
  kDone,
  kFailed,
  kCancelled,
  kInterrupted
};
const char* to_string(JobState state);
std::optional<JobState> parse_job_state(const std::string& name);
bool job_transition_allowed(JobState from, JobState to);
bool job_state_final(JobState state);  // done, failed, cancelled

// What the build found about the printable toy (report.json's `print` block, cli.md): shown on
// the staff screen; a toy on its own plinth is printed without a printer-made base.
struct ToyChecks {
  double tipping_angle_deg = -1;         // the smallest tilt that tips it over; < 0: unknown
  std::vector<std::string> small_parts;  // appendages that could break off and be swallowed
  bool plinth = false;                   // stands on a plinth the build added
  bool known() const { return tipping_angle_deg >= 0 || !small_parts.empty() || plinth; }
};

struct Job {
  int64_t id = 0;
  std::string session;
  std::string claim_code;
  std::string model_path;
  std::string sha256;
  JobState state = JobState::kQueued;
  int printer_job_id = 0;
  std::string message;               // last reason, for staff
  int64_t created = 0, updated = 0;  // unix seconds
  bool approved = true;
  int64_t reprint_of = 0;         // 0 for an original job
  bool cancel_requested = false;  // staff asked; the printer thread cancels it at the printer
  // The slicer's estimates for a sliced (filament) job; 0 when unknown (IPP jobs).
  double estimated_print_s = 0;
  double filament_g = 0, filament_mm = 0;  // all extruders together
  ToyChecks toy;                           // unknown for a build without them (set_toy_checks)
};

// Why a queue operation failed; success is the Expected's value.
enum class QueueErrc {
  kDuplicate,  // the database refused a second original job for the session's model
  kIllegal,    // not an edge of the transition graph, or the job is in the wrong state
  kNotFound,   // no such job
  kDiskFull,   // SQLITE_FULL: the file system, or the page cap, is full
  kBadInput,   // the arguments (or the model file) are not acceptable
  kIo,         // any other database failure
};
using QueueError = cs::Error<QueueErrc>;
// `return queue_error(code, message);` from a function returning any Expected<T, QueueError>.
inline cs::Unexpected<QueueError> queue_error(QueueErrc code, std::string message) {
  return cs::Unexpected(QueueError{code, std::move(message)});
}

// A queued job. `duplicate`: the session had already queued this model, and job_id is that
// earlier job's (not an error: the child's print is in the queue).
struct Enqueued {
  int64_t job_id = 0;
  bool duplicate = false;
};

class JobQueue {
 public:
  struct Options {
    int64_t max_page_count = 0;  // caps the database size (pages of 4 KiB); 0 = no cap
  };
  // The error (kIo) says which step failed and SQLite's reason.
  static cs::Expected<std::unique_ptr<JobQueue>, QueueError> open(const std::string& db_path,
                                                                  Options options);
  static cs::Expected<std::unique_ptr<JobQueue>, QueueError> open(const std::string& db_path) {
    return open(db_path, Options{});
  }
  ~JobQueue();

  // Hashes the model and inserts a queued job. When the session already has an original job
  // for the same model, that job's id with `duplicate` set.
  cs::Expected<Enqueued, QueueError> enqueue(const std::string& session,
                                             const std::string& claim_code,
                                             const std::string& model_path, bool approved = true);
  // Guarded state change, one transaction. `printer_job_id` > 0 is stored with the change.
  cs::Expected<void, QueueError> transition(int64_t id, JobState to,
                                            const std::string& message = {},
                                            int printer_job_id = 0);
  cs::Expected<void, QueueError> approve(int64_t id);
  // Stores the slicer's estimates with the job (seconds, grams, millimetres; >= 0, finite).
  cs::Expected<void, QueueError> set_estimates(int64_t id, double print_s, double filament_g,
                                               double filament_mm);
  // Stores the build's checks of the toy with the job (tipping angle finite and at most 90 or
  // negative for unknown; part names non-empty, one line each). A reprint keeps them.
  cs::Expected<void, QueueError> set_toy_checks(int64_t id, const ToyChecks& toy);
  // Staff: a new queued job for the same model (after failed, cancelled, interrupted, done);
  // the new job's id.
  cs::Expected<int64_t, QueueError> reprint(int64_t id);
  // Staff cancel, safe from any process: a queued or interrupted job is cancelled at once; a
  // job at the printer (sending, sent, printing) is marked, and the process that holds the
  // printer cancels it there (pending USB transfers, then IPP Cancel-Job) and records it.
  // kIllegal for a job that already ended.
  cs::Expected<void, QueueError> request_cancel(int64_t id);
  // The oldest job at the printer that staff asked to cancel.
  std::optional<Job> cancel_requested() const;

  std::optional<Job> get(int64_t id) const;
  std::vector<Job> list() const;                            // all jobs, oldest first
  std::optional<Job> next_to_send() const;                  // oldest approved queued job
  std::optional<Job> in_flight() const;                     // a job in sent/printing, if any
  int jobs_ahead_of(int64_t id) const;                      // active jobs created before it
  std::vector<Job> active_jobs_ahead_of(int64_t id) const;  // the same jobs, oldest first
  int jobs_created_since(int64_t unix_seconds) const;       // for the daily cap

  // After a restart: a job left in `sending` may be half-received: it becomes interrupted
  // (cancelled, if staff had asked for that).
  // sent/printing jobs keep their state (the printer job id is known: tracking resumes).
  //
  // Schema: PRAGMA user_version 3. open() upgrades older databases (no cancel_requested,
  // no estimate columns, no toy checks) in one transaction: either every column is added or
  // none.
  int recover_after_restart();

 private:
  explicit JobQueue(sqlite3* db) : db_(db) {}
  cs::Unexpected<QueueError> exec_error(const char* what) const;  // SQLite's last error
  sqlite3* db_;
};

}  // namespace cs::printer
