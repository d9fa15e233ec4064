#include "printer_link/job_queue.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <thread>

#include "printer_link/printer_driver.h"  // sha256_file

namespace cs::printer {

const char* to_string(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "queued";
    case JobState::kSending:
      return "sending";
    case JobState::kSent:
      return "sent";
    case JobState::kPrinting:
      return "printing";
    case JobState::kDone:
      return "done";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
    case JobState::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

std::optional<JobState> parse_job_state(const std::string& name) {
  for (JobState s :
       {JobState::kQueued, JobState::kSending, JobState::kSent, JobState::kPrinting,
        JobState::kDone, JobState::kFailed, JobState::kCancelled, JobState::kInterrupted})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

bool job_transition_allowed(JobState from, JobState to) {
  using S = JobState;
  switch (from) {
    case S::kQueued:
      return to == S::kSending || to == S::kCancelled || to == S::kFailed;
    case S::kSending:
      return to == S::kSent || to == S::kQueued || to == S::kFailed || to == S::kInterrupted ||
             to == S::kCancelled;
    case S::kSent:
      return to == S::kPrinting || to == S::kDone || to == S::kFailed || to == S::kCancelled ||
             to == S::kInterrupted;
    case S::kPrinting:
      return to == S::kDone || to == S::kFailed || to == S::kCancelled || to == S::kInterrupted;
    case S::kInterrupted:
      return to == S::kCancelled;
    case S::kDone:
    case S::kFailed:
    case S::kCancelled:
      return false;
  }
  return false;
}

bool job_state_final(JobState state) {
  return state == JobState::kDone || state == JobState::kFailed || state == JobState::kCancelled;
}

namespace {

int64_t now() { return static_cast<int64_t>(std::time(nullptr)); }

class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) { sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool ok() const { return stmt_ != nullptr; }
  Stmt& bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  int step() { return stmt_ ? sqlite3_step(stmt_) : SQLITE_ERROR; }
  Stmt& bind_real(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kJobColumns =
    "id, session, claim_code, model_path, sha256, state, printer_job_id, message, created, "
    "updated, approved, reprint_of, cancel_requested, estimated_print_s, filament_g, filament_mm, "
    "tipping_angle_deg, small_parts, plinth";

// small_parts is stored one name per line.
std::string join_lines(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : "\n") + n;
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    if (end > at) out.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

Job read_job(const Stmt& s) {
  Job j;
  j.id = s.integer(0);
  j.session = s.text(1);
  j.claim_code = s.text(2);
  j.model_path = s.text(3);
  j.sha256 = s.text(4);
  j.state = parse_job_state(s.text(5)).value_or(JobState::kInterrupted);
  j.printer_job_id = static_cast<int>(s.integer(6));
  j.message = s.text(7);
  j.created = s.integer(8);
  j.updated = s.integer(9);
  j.approved = s.integer(10) != 0;
  j.reprint_of = s.integer(11);
  j.cancel_requested = s.integer(12) != 0;
  j.estimated_print_s = s.real(13);
  j.filament_g = s.real(14);
  j.filament_mm = s.real(15);
  j.toy.tipping_angle_deg = s.real(16);
  j.toy.small_parts = split_lines(s.text(17));
  j.toy.plinth = s.integer(18) != 0;
  return j;
}

QueueErrc code_of(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL:
      return QueueErrc::kDiskFull;
    case SQLITE_CONSTRAINT:
      return QueueErrc::kDuplicate;
    default:
      return QueueErrc::kIo;
  }
}

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() succeeded.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {
    rc_ = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  }
  ~Transaction() {
    if (rc_ == SQLITE_OK && !done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  bool begun() const { return rc_ == SQLITE_OK; }
  int begin_rc() const { return rc_; }
  int commit() {
    const int rc = sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
    if (rc == SQLITE_OK) done_ = true;
    return rc;
  }

 private:
  sqlite3* db_;
  int rc_;
  bool done_ = false;
};

int log_event(sqlite3* db, int64_t job, const char* from, const char* to,
              const std::string& message) {
  Stmt s(db,
         "INSERT INTO job_events(job, at, from_state, to_state, message) "
         "VALUES(?, ?, ?, ?, ?)");
  s.bind(1, job)
      .bind(2, now())
      .bind(3, std::string(from ? from : ""))
      .bind(4, std::string(to))
      .bind(5, message);
  return s.step();
}

// Databases from before staff cancel (user_version 0), before the slicer's estimates
// (user_version 1) and before the toy checks (user_version 2) get the missing columns, all in
// one transaction, so that a crash halfway leaves the old schema, never half a new one.
constexpr int kSchemaVersion = 3;
bool upgrade_schema(sqlite3* db) {
  {
    Stmt version(db, "PRAGMA user_version");
    if (version.step() == SQLITE_ROW && version.integer(0) >= kSchemaVersion) return true;
  }
  Transaction tx(db);
  if (!tx.begun()) return false;
  std::vector<std::string> have;
  {
    Stmt columns(db, "PRAGMA table_info(jobs)");
    while (columns.step() == SQLITE_ROW) have.push_back(columns.text(1));
  }
  const std::pair<const char*, const char*> wanted[] = {
      {"cancel_requested", "INTEGER NOT NULL DEFAULT 0"},
      {"estimated_print_s", "REAL NOT NULL DEFAULT 0"},
      {"filament_g", "REAL NOT NULL DEFAULT 0"},
      {"filament_mm", "REAL NOT NULL DEFAULT 0"},
      {"tipping_angle_deg", "REAL NOT NULL DEFAULT -1"},
      {"small_parts", "TEXT NOT NULL DEFAULT ''"},
      {"plinth", "INTEGER NOT NULL DEFAULT 0"}};
  for (const auto& [name, type] : wanted) {
    if (std::find(have.begin(), have.end(), name) != have.end()) continue;
    const std::string sql = std::string("ALTER TABLE jobs ADD COLUMN ") + name + " " + type;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return false;
  }
  const std::string pragma = "PRAGMA user_version=" + std::to_string(kSchemaVersion);
  if (sqlite3_exec(db, pragma.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return false;
  return tx.commit() == SQLITE_OK;
}

}  // namespace

cs::Expected<std::unique_ptr<JobQueue>, QueueError> JobQueue::open(const std::string& db_path,
                                                                   Options options) {
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(db_path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  auto fail = [&](const std::string& what) {
    std::string message = what + ": " + (db ? sqlite3_errmsg(db) : "out of memory");
    sqlite3_close(db);
    return queue_error(QueueErrc::kIo, std::move(message));
  };
  if (rc != SQLITE_OK) return fail("open " + db_path);
  sqlite3_busy_timeout(db, 5000);
  const char* schema =
      "PRAGMA journal_mode=WAL;"
      "PRAGMA synchronous=FULL;"
      "CREATE TABLE IF NOT EXISTS jobs("
      " id INTEGER PRIMARY KEY AUTOINCREMENT,"
      " session TEXT NOT NULL, claim_code TEXT NOT NULL, model_path TEXT NOT NULL,"
      " sha256 TEXT NOT NULL, state TEXT NOT NULL,"
      " printer_job_id INTEGER NOT NULL DEFAULT 0, message TEXT NOT NULL DEFAULT '',"
      " created INTEGER NOT NULL, updated INTEGER NOT NULL,"
      " approved INTEGER NOT NULL DEFAULT 1, reprint_of INTEGER NOT NULL DEFAULT 0,"
      " cancel_requested INTEGER NOT NULL DEFAULT 0,"
      " estimated_print_s REAL NOT NULL DEFAULT 0, filament_g REAL NOT NULL DEFAULT 0,"
      " filament_mm REAL NOT NULL DEFAULT 0, tipping_angle_deg REAL NOT NULL DEFAULT -1,"
      " small_parts TEXT NOT NULL DEFAULT '', plinth INTEGER NOT NULL DEFAULT 0);"
      "CREATE UNIQUE INDEX IF NOT EXISTS jobs_dedupe ON jobs(session, sha256)"
      " WHERE reprint_of = 0;"
      "CREATE TABLE IF NOT EXISTS job_events("
      " id INTEGER PRIMARY KEY, job INTEGER NOT NULL, at INTEGER NOT NULL,"
      " from_state TEXT NOT NULL, to_state TEXT NOT NULL, message TEXT NOT NULL);";
  // Switching to WAL needs a moment alone with the file and does not wait on the busy
  // handler: when another process (staff command, restarting daemon) opens the database at
  // the same time, retry for up to 5 s instead of failing the start.
  bool wal = false;
  for (int attempt = 0; attempt < 100 && !wal; ++attempt) {
    if (attempt) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int schema_rc = sqlite3_exec(db, schema, nullptr, nullptr, nullptr);
    if (schema_rc != SQLITE_OK && (schema_rc & 0xff) != SQLITE_BUSY &&
        (schema_rc & 0xff) != SQLITE_LOCKED)
      return fail("schema");
    Stmt mode(db, "PRAGMA journal_mode");
    wal = schema_rc == SQLITE_OK && mode.step() == SQLITE_ROW && mode.text(0) == "wal";
  }
  if (!wal) return fail("WAL mode refused");
  if (!upgrade_schema(db)) return fail("schema upgrade");
  if (options.max_page_count > 0) {
    const std::string pragma = "PRAGMA max_page_count=" + std::to_string(options.max_page_count);
    sqlite3_exec(db, pragma.c_str(), nullptr, nullptr, nullptr);
  }
  return std::unique_ptr<JobQueue>(new JobQueue(db));
}

JobQueue::~JobQueue() { sqlite3_close(db_); }

cs::Unexpected<QueueError> JobQueue::exec_error(const char* what) const {
  const int rc = sqlite3_extended_errcode(db_);
  return queue_error(code_of(rc), std::string(what) + ": " + sqlite3_errmsg(db_));
}

cs::Expected<Enqueued, QueueError> JobQueue::enqueue(const std::string& session,
                                                     const std::string& claim_code,
                                                     const std::string& model_path, bool approved) {
  if (session.empty() || claim_code.empty())
    return queue_error(QueueErrc::kBadInput, "session and claim code are required");
  const std::string hash = sha256_file(model_path);
  if (hash.empty())
    return queue_error(QueueErrc::kBadInput, "model file unreadable: " + model_path);
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  {
    Stmt find(db_, "SELECT id FROM jobs WHERE session = ? AND sha256 = ? AND reprint_of = 0");
    find.bind(1, session).bind(2, hash);
    if (find.step() == SQLITE_ROW) return Enqueued{find.integer(0), true};
  }
  Stmt insert(db_,
              "INSERT INTO jobs(session, claim_code, model_path, sha256, state, created, "
              "updated, approved) VALUES(?, ?, ?, ?, 'queued', ?, ?, ?)");
  const int64_t t = now();
  insert.bind(1, session)
      .bind(2, claim_code)
      .bind(3, model_path)
      .bind(4, hash)
      .bind(5, t)
      .bind(6, t)
      .bind(7, approved ? 1 : 0);
  if (insert.step() != SQLITE_DONE) return exec_error("insert job");
  const int64_t id = sqlite3_last_insert_rowid(db_);
  if (log_event(db_, id, "", "queued", "") != SQLITE_DONE) return exec_error("log event");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return Enqueued{id, false};
}

cs::Expected<void, QueueError> JobQueue::transition(int64_t id, JobState to,
                                                    const std::string& message,
                                                    int printer_job_id) {
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  Stmt get_state(db_, "SELECT state FROM jobs WHERE id = ?");
  get_state.bind(1, id);
  if (get_state.step() != SQLITE_ROW) return queue_error(QueueErrc::kNotFound, "no such job");
  const std::string from_name = get_state.text(0);
  const auto from = parse_job_state(from_name);
  if (!from || !job_transition_allowed(*from, to))
    return queue_error(QueueErrc::kIllegal, "job " + std::to_string(id) + ": " + from_name +
                                                " -> " + to_string(to) + " is not allowed");
  Stmt update(db_,
              "UPDATE jobs SET state = ?, message = ?, updated = ?,"
              " printer_job_id = CASE WHEN ? > 0 THEN ? ELSE printer_job_id END WHERE id = ?");
  update.bind(1, std::string(to_string(to)))
      .bind(2, message)
      .bind(3, now())
      .bind(4, printer_job_id)
      .bind(5, printer_job_id)
      .bind(6, id);
  if (update.step() != SQLITE_DONE) return exec_error("update job");
  if (log_event(db_, id, from_name.c_str(), to_string(to), message) != SQLITE_DONE)
    return exec_error("log event");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return {};
}

cs::Expected<void, QueueError> JobQueue::approve(int64_t id) {
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  Stmt update(db_, "UPDATE jobs SET approved = 1, updated = ? WHERE id = ? AND state = 'queued'");
  update.bind(1, now()).bind(2, id);
  if (update.step() != SQLITE_DONE) return exec_error("approve");
  if (sqlite3_changes(db_) != 1)
    return queue_error(QueueErrc::kNotFound, "no queued job with that id");
  if (log_event(db_, id, "queued", "queued", "approved by staff") != SQLITE_DONE)
    return exec_error("log event");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return {};
}

cs::Expected<void, QueueError> JobQueue::set_estimates(int64_t id, double print_s,
                                                       double filament_g, double filament_mm) {
  for (double v : {print_s, filament_g, filament_mm})
    if (!std::isfinite(v) || v < 0)
      return queue_error(QueueErrc::kBadInput, "estimates must be finite and not negative");
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  Stmt update(db_,
              "UPDATE jobs SET estimated_print_s = ?, filament_g = ?, filament_mm = ?, "
              "updated = ? WHERE id = ?");
  update.bind_real(1, print_s)
      .bind_real(2, filament_g)
      .bind_real(3, filament_mm)
      .bind(4, now())
      .bind(5, id);
  if (update.step() != SQLITE_DONE) return exec_error("set estimates");
  if (sqlite3_changes(db_) != 1) return queue_error(QueueErrc::kNotFound, "no such job");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return {};
}

cs::Expected<void, QueueError> JobQueue::set_toy_checks(int64_t id, const ToyChecks& toy) {
  if (!std::isfinite(toy.tipping_angle_deg) || toy.tipping_angle_deg > 90)
    return queue_error(QueueErrc::kBadInput,
                       "the tipping angle must be finite, at most 90 degrees");
  for (const std::string& name : toy.small_parts)
    if (name.empty() || name.find('\n') != std::string::npos)
      return queue_error(QueueErrc::kBadInput, "small part names must be one non-empty line each");
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  Stmt update(db_,
              "UPDATE jobs SET tipping_angle_deg = ?, small_parts = ?, plinth = ?, updated = ? "
              "WHERE id = ?");
  update.bind_real(1, toy.tipping_angle_deg < 0 ? -1.0 : toy.tipping_angle_deg)
      .bind(2, join_lines(toy.small_parts))
      .bind(3, int64_t{toy.plinth})
      .bind(4, now())
      .bind(5, id);
  if (update.step() != SQLITE_DONE) return exec_error("set toy checks");
  if (sqlite3_changes(db_) != 1) return queue_error(QueueErrc::kNotFound, "no such job");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return {};
}

cs::Expected<int64_t, QueueError> JobQueue::reprint(int64_t id) {
  auto job = get(id);
  if (!job) return queue_error(QueueErrc::kNotFound, "no such job");
  if (job->state != JobState::kFailed && job->state != JobState::kCancelled &&
      job->state != JobState::kInterrupted && job->state != JobState::kDone)
    return queue_error(QueueErrc::kIllegal, "job is still active; cancel it first");
  if (sha256_file(job->model_path) != job->sha256)
    return queue_error(QueueErrc::kBadInput, "the model file is gone or changed (retention?)");
  Transaction tx(db_);
  if (!tx.begun()) return exec_error("begin");
  Stmt insert(db_,
              "INSERT INTO jobs(session, claim_code, model_path, sha256, state, created, "
              "updated, approved, reprint_of, estimated_print_s, filament_g, filament_mm, "
              "tipping_angle_deg, small_parts, plinth) "
              "VALUES(?, ?, ?, ?, 'queued', ?, ?, 1, ?, ?, ?, ?, ?, ?, ?)");
  const int64_t t = now();
  insert.bind(1, job->session)
      .bind(2, job->claim_code)
      .bind(3, job->model_path)
      .bind(4, job->sha256)
      .bind(5, t)
      .bind(6, t)
      .bind(7, id)
      .bind_real(8, job->estimated_print_s)  // the same model: the same estimates
      .bind_real(9, job->filament_g)
      .bind_real(10, job->filament_mm)
      .bind_real(11, job->toy.tipping_angle_deg)  // and the same toy
      .bind(12, join_lines(job->toy.small_parts))
      .bind(13, int64_t{job->toy.plinth});
  if (insert.step() != SQLITE_DONE) return exec_error("insert reprint");
  const int64_t new_id = sqlite3_last_insert_rowid(db_);
  if (log_event(db_, new_id, "", "queued", "staff reprint of job " + std::to_string(id)) !=
      SQLITE_DONE)
    return exec_error("log event");
  if (tx.commit() != SQLITE_OK) return exec_error("commit");
  return new_id;
}

cs::Expected<void, QueueError> JobQueue::request_cancel(int64_t id) {
  // The printer thread may move the job on between the read and the write: retry then.
  for (int attempt = 0; attempt < 5; ++attempt) {
    auto job = get(id);
    if (!job) return queue_error(QueueErrc::kNotFound, "no such job");
    if (job_state_final(job->state))
      return queue_error(QueueErrc::kIllegal, std::string("job already ") + to_string(job->state));
    if (job->state == JobState::kQueued || job->state == JobState::kInterrupted) {
      auto cancelled = transition(id, JobState::kCancelled, "cancelled by staff");
      if (cancelled || cancelled.error().code != QueueErrc::kIllegal) return cancelled;
      continue;
    }
    Transaction tx(db_);
    if (!tx.begun()) return exec_error("begin");
    Stmt update(db_,
                "UPDATE jobs SET cancel_requested = 1, updated = ? WHERE id = ? AND state = ?");
    update.bind(1, now()).bind(2, id).bind(3, std::string(to_string(job->state)));
    if (update.step() != SQLITE_DONE) return exec_error("request cancel");
    if (sqlite3_changes(db_) != 1) continue;
    if (log_event(db_, id, to_string(job->state), to_string(job->state),
                  "cancel requested by staff") != SQLITE_DONE)
      return exec_error("log event");
    if (tx.commit() != SQLITE_OK) return exec_error("commit");
    return {};
  }
  return queue_error(QueueErrc::kIo, "the job kept changing state; try again");
}

std::optional<Job> JobQueue::cancel_requested() const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE cancel_requested = 1 AND state IN ('sending', 'sent', "
               "'printing') ORDER BY id LIMIT 1")
                  .c_str());
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return read_job(s);
}

std::optional<Job> JobQueue::get(int64_t id) const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?").c_str());
  s.bind(1, id);
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return read_job(s);
}

std::vector<Job> JobQueue::list() const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs ORDER BY id").c_str());
  std::vector<Job> out;
  while (s.step() == SQLITE_ROW) out.push_back(read_job(s));
  return out;
}

std::optional<Job> JobQueue::next_to_send() const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE state = 'queued' AND approved = 1 ORDER BY id LIMIT 1")
                  .c_str());
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return read_job(s);
}

std::optional<Job> JobQueue::in_flight() const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE state IN ('sent', 'printing') ORDER BY id LIMIT 1")
                  .c_str());
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return read_job(s);
}

int JobQueue::jobs_ahead_of(int64_t id) const {
  Stmt s(db_,
         "SELECT COUNT(*) FROM jobs WHERE id < ? AND state IN "
         "('queued', 'sending', 'sent', 'printing')");
  s.bind(1, id);
  return s.step() == SQLITE_ROW ? static_cast<int>(s.integer(0)) : 0;
}

std::vector<Job> JobQueue::active_jobs_ahead_of(int64_t id) const {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE id < ? AND state IN ('queued', 'sending', 'sent', 'printing')"
               " ORDER BY id")
                  .c_str());
  s.bind(1, id);
  std::vector<Job> out;
  while (s.step() == SQLITE_ROW) out.push_back(read_job(s));
  return out;
}

int JobQueue::jobs_created_since(int64_t unix_seconds) const {
  Stmt s(db_, "SELECT COUNT(*) FROM jobs WHERE created >= ? AND reprint_of = 0");
  s.bind(1, unix_seconds);
  return s.step() == SQLITE_ROW ? static_cast<int>(s.integer(0)) : 0;
}

int JobQueue::recover_after_restart() {
  int changed = 0;
  for (const Job& job : list())
    if (job.state == JobState::kSending &&
        (job.cancel_requested
             ? transition(job.id, JobState::kCancelled,
                          "cancelled by staff; the daemon stopped while sending it")
             : transition(job.id, JobState::kInterrupted,
                          "daemon stopped while sending: check the printer, then reprint or "
                          "dismiss")))
      ++changed;
  return changed;
}

}  // namespace cs::printer
