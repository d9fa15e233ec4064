#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include "printer_link/job_queue.h"
#include "printer_link/printer_driver.h"
#include "tests/printer_link/error_codes.h"
#include "tests/printer_link/ipp_test_printer.h"

using namespace cs::printer;
using cs::testing::code_of;
using cs::testing::message_of;

namespace {

constexpr JobState kAll[] = {JobState::kQueued,    JobState::kSending,    JobState::kSent,
                             JobState::kPrinting,  JobState::kDone,       JobState::kFailed,
                             JobState::kCancelled, JobState::kInterrupted};

// A new job (not a duplicate of the session's earlier one).
bool newly_queued(const cs::Expected<Enqueued, QueueError>& result) {
  return result && !result->duplicate;
}

// The queue, or null (and a test failure with the reason).
std::unique_ptr<JobQueue> open_queue(const std::string& db_path, JobQueue::Options options = {}) {
  auto opened = JobQueue::open(db_path, options);
  if (!opened) {
    ADD_FAILURE() << opened.error().message;
    return nullptr;
  }
  return std::move(opened).value();
}

class JobQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cs::testing::make_temp_dir("queue");
    db_ = dir_ + "/jobs.sqlite";
    model_ = write_model("a.3mf", "model A");
    queue_ = open_queue(db_);
    ASSERT_NE(queue_, nullptr);
  }
  void TearDown() override {
    queue_.reset();
    cs::testing::remove_tree(dir_);
  }
  std::string write_model(const std::string& name, const std::string& content) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  // A fresh job driven along legal edges into `state`.
  int64_t job_in(JobState state, const std::string& session) {
    const auto r = queue_->enqueue(session, "ABC-123", model_);
    EXPECT_TRUE(newly_queued(r)) << message_of(r);
    const int64_t id = r.value_or(Enqueued{}).job_id;
    std::vector<JobState> path;
    switch (state) {
      case JobState::kQueued:
        break;
      case JobState::kSending:
        path = {JobState::kSending};
        break;
      case JobState::kSent:
        path = {JobState::kSending, JobState::kSent};
        break;
      case JobState::kPrinting:
        path = {JobState::kSending, JobState::kSent, JobState::kPrinting};
        break;
      case JobState::kDone:
        path = {JobState::kSending, JobState::kSent, JobState::kPrinting, JobState::kDone};
        break;
      case JobState::kFailed:
        path = {JobState::kFailed};
        break;
      case JobState::kCancelled:
        path = {JobState::kCancelled};
        break;
      case JobState::kInterrupted:
        path = {JobState::kSending, JobState::kInterrupted};
        break;
    }
    for (JobState s : path) EXPECT_TRUE(queue_->transition(id, s, "", 7));
    EXPECT_EQ(queue_->get(id)->state, state);
    return id;
  }

  std::string dir_, db_, model_;
  std::unique_ptr<JobQueue> queue_;
};

TEST_F(JobQueueTest, OnlyTheDocumentedTransitionsAreAccepted) {
  // The graph of job_queue.h, written out independently of the code's table.
  const std::set<std::pair<JobState, JobState>> legal = {
      {JobState::kQueued, JobState::kSending},
      {JobState::kQueued, JobState::kCancelled},
      {JobState::kQueued, JobState::kFailed},
      {JobState::kSending, JobState::kSent},
      {JobState::kSending, JobState::kQueued},
      {JobState::kSending, JobState::kFailed},
      {JobState::kSending, JobState::kInterrupted},
      {JobState::kSending, JobState::kCancelled},
      {JobState::kSent, JobState::kPrinting},
      {JobState::kSent, JobState::kDone},
      {JobState::kSent, JobState::kFailed},
      {JobState::kSent, JobState::kCancelled},
      {JobState::kSent, JobState::kInterrupted},
      {JobState::kPrinting, JobState::kDone},
      {JobState::kPrinting, JobState::kFailed},
      {JobState::kPrinting, JobState::kCancelled},
      {JobState::kPrinting, JobState::kInterrupted},
      {JobState::kInterrupted, JobState::kCancelled}};
  int session = 0;
  int refused = 0;
  for (JobState from : kAll) {
    for (JobState to : kAll) {
      std::string name = std::to_string(session++);
      name += "s";
      const int64_t id = job_in(from, name);
      const auto r = queue_->transition(id, to);
      const bool expect_ok = legal.count({from, to}) > 0;
      EXPECT_EQ(r.has_value(), expect_ok)
          << to_string(from) << " -> " << to_string(to) << ": " << message_of(r);
      EXPECT_EQ(job_transition_allowed(from, to), expect_ok);
      if (!expect_ok) {
        ++refused;
        EXPECT_EQ(code_of(r), QueueErrc::kIllegal);
        EXPECT_EQ(queue_->get(id)->state, from);  // refused: nothing changed
      } else {
        EXPECT_EQ(queue_->get(id)->state, to);
      }
    }
  }
  EXPECT_EQ(refused, 64 - 18);
}

TEST_F(JobQueueTest, StaffCancelRequestsAreCancelsOrMarksByState) {
  // queued and interrupted: cancelled at once; at the printer: marked for the printer thread;
  // ended: refused. A request left when the daemon died while sending ends cancelled.
  const int64_t queued = job_in(JobState::kQueued, "c1");
  EXPECT_TRUE(queue_->request_cancel(queued));
  EXPECT_EQ(queue_->get(queued)->state, JobState::kCancelled);
  const int64_t interrupted = job_in(JobState::kInterrupted, "c2");
  EXPECT_TRUE(queue_->request_cancel(interrupted));
  EXPECT_EQ(queue_->get(interrupted)->state, JobState::kCancelled);
  EXPECT_EQ(code_of(queue_->request_cancel(queued)), QueueErrc::kIllegal);
  EXPECT_EQ(code_of(queue_->request_cancel(9999)), QueueErrc::kNotFound);
  EXPECT_FALSE(queue_->cancel_requested());
  const int64_t printing = job_in(JobState::kPrinting, "c3");
  const int64_t sending = job_in(JobState::kSending, "c4");
  EXPECT_TRUE(queue_->request_cancel(sending));
  EXPECT_TRUE(queue_->request_cancel(printing));
  EXPECT_EQ(queue_->get(printing)->state, JobState::kPrinting);  // only marked
  EXPECT_TRUE(queue_->get(printing)->cancel_requested);
  ASSERT_TRUE(queue_->cancel_requested());
  EXPECT_EQ(queue_->cancel_requested()->id, printing);  // oldest first
  EXPECT_EQ(queue_->recover_after_restart(), 1);
  EXPECT_EQ(queue_->get(sending)->state, JobState::kCancelled);
  EXPECT_EQ(queue_->get(printing)->state, JobState::kPrinting);
}

TEST_F(JobQueueTest, DatabaseIsInWalModeAndSurvivesReopen) {
  const int64_t id = job_in(JobState::kSent, "s1");
  queue_.reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
  sqlite3_close(db);
  queue_ = open_queue(db_);
  ASSERT_NE(queue_, nullptr);
  auto job = queue_->get(id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::kSent);
  EXPECT_EQ(job->printer_job_id, 7);
  EXPECT_EQ(job->claim_code, "ABC-123");
}

TEST_F(JobQueueTest, HashIsStoredAndDedupeIsPerSessionAndModel) {
  const auto first = queue_->enqueue("s1", "AAA-111", model_);
  ASSERT_TRUE(newly_queued(first));
  EXPECT_EQ(queue_->get(first->job_id)->sha256, sha256_file(model_));
  EXPECT_EQ(queue_->get(first->job_id)->sha256.size(), 64u);
  const auto again = queue_->enqueue("s1", "AAA-111", model_);
  ASSERT_TRUE(again) << message_of(again);
  EXPECT_TRUE(again->duplicate);
  EXPECT_EQ(again->job_id, first->job_id);
  // Another child drew the same creature: a different session prints it too.
  EXPECT_TRUE(newly_queued(queue_->enqueue("s2", "BBB-222", model_)));
  // The same session with a changed model is a new job.
  EXPECT_TRUE(newly_queued(queue_->enqueue("s1", "AAA-111", write_model("b.3mf", "model B"))));
  // A copy of the same bytes under another name is still the same model.
  const auto copy = queue_->enqueue("s1", "AAA-111", write_model("c.3mf", "model A"));
  EXPECT_TRUE(copy && copy->duplicate);
  EXPECT_EQ(queue_->list().size(), 3u);
  EXPECT_EQ(code_of(queue_->enqueue("s3", "CCC-333", dir_ + "/missing.3mf")), QueueErrc::kBadInput);
}

TEST_F(JobQueueTest, RestartTurnsSendingIntoInterruptedAndKeepsTheRest) {
  const int64_t sending = job_in(JobState::kSending, "s1");
  const int64_t sent = job_in(JobState::kSent, "s2");
  const int64_t queued = job_in(JobState::kQueued, "s3");
  EXPECT_EQ(queue_->recover_after_restart(), 1);
  EXPECT_EQ(queue_->get(sending)->state, JobState::kInterrupted);
  EXPECT_EQ(queue_->get(sent)->state, JobState::kSent);
  EXPECT_EQ(queue_->get(queued)->state, JobState::kQueued);
  // Interrupted jobs are never picked up again by the sender.
  EXPECT_EQ(queue_->next_to_send()->id, queued);
}

TEST_F(JobQueueTest, StaffReprintMakesANewJobOnlyForFinishedOnes) {
  const int64_t interrupted = job_in(JobState::kInterrupted, "s1");
  const int64_t active = job_in(JobState::kPrinting, "s2");
  EXPECT_EQ(code_of(queue_->reprint(active)), QueueErrc::kIllegal);
  const auto r = queue_->reprint(interrupted);
  ASSERT_TRUE(r) << message_of(r);
  auto copy = queue_->get(*r);
  EXPECT_EQ(copy->state, JobState::kQueued);
  EXPECT_EQ(copy->reprint_of, interrupted);
  EXPECT_EQ(copy->sha256, queue_->get(interrupted)->sha256);
  std::filesystem::remove(model_);  // retention deleted the model
  EXPECT_EQ(code_of(queue_->reprint(interrupted)), QueueErrc::kBadInput);
}

TEST_F(JobQueueTest, ApprovalHoldsAJobBack) {
  const auto r = queue_->enqueue("s1", "AAA-111", model_, /*approved=*/false);
  ASSERT_TRUE(newly_queued(r));
  EXPECT_FALSE(queue_->next_to_send());
  EXPECT_TRUE(queue_->approve(r->job_id));
  EXPECT_EQ(queue_->next_to_send()->id, r->job_id);
  EXPECT_EQ(queue_->jobs_created_since(0), 1);
}

TEST_F(JobQueueTest, FullDiskOnEnqueueLosesNothing) {
  const int64_t existing = job_in(JobState::kQueued, "s0");
  queue_.reset();
  // Cap the database at its current size: the next insert needs a page it cannot get,
  // exactly the SQLITE_FULL a full file system gives.
  sqlite3* db = nullptr;
  sqlite3_open(db_.c_str(), &db);
  sqlite3_exec(db, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA page_count", -1, &st, nullptr);
  sqlite3_step(st);
  const int64_t pages = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  queue_ = open_queue(db_, {pages});
  ASSERT_NE(queue_, nullptr);
  int full = 0;
  for (int i = 0; i < 200 && full == 0; ++i) {
    std::string session(400, 'x');  // long keys fill pages fast
    session += std::to_string(i);
    const auto r = queue_->enqueue(session, "ZZZ-999", model_);
    if (code_of(r) == QueueErrc::kDiskFull) {
      ++full;
    } else {
      ASSERT_TRUE(newly_queued(r)) << message_of(r);
    }
  }
  ASSERT_EQ(full, 1) << "the capped database never filled";
  const auto before = queue_->list();
  EXPECT_EQ(queue_->get(existing)->state, JobState::kQueued);  // earlier jobs intact
  queue_.reset();
  queue_ = open_queue(db_);  // space is back
  ASSERT_NE(queue_, nullptr);
  EXPECT_EQ(queue_->list().size(), before.size());  // the failed insert left nothing behind
  EXPECT_TRUE(newly_queued(queue_->enqueue("after", "YYY-888", model_)));
}

}  // namespace

#include <sys/mount.h>

namespace {

// The same on a real full file system: a 512 KiB tmpfs (needs CAP_SYS_ADMIN; skipped without).
TEST(JobQueueDisk, FullTmpfsOnEnqueueLosesNothing) {
  const std::string dir = cs::testing::make_temp_dir("tmpfs");
  const std::string mnt = dir + "/mnt";
  std::filesystem::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=512k") != 0) {
    cs::testing::remove_tree(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (not root / no CAP_SYS_ADMIN)";
  }
  const std::string model = dir + "/model.3mf";
  std::ofstream(model, std::ios::binary) << "model";
  {
    auto queue = open_queue(mnt + "/jobs.sqlite");
    ASSERT_NE(queue, nullptr);
    ASSERT_TRUE(newly_queued(queue->enqueue("first", "AAA-111", model)));
    {  // fill the file system to the last byte
      std::ofstream filler(mnt + "/filler", std::ios::binary);
      const std::string block(4096, 'f');
      for (int i = 0; i < 1024 && filler; ++i) filler.write(block.data(), block.size());
    }
    std::optional<QueueErrc> code;
    std::string message;
    for (int i = 0; i < 50 && code != QueueErrc::kDiskFull; ++i) {
      std::string session(2000, 's');
      session += std::to_string(i);
      const auto r = queue->enqueue(session, "BBB-222", model);
      code = code_of(r);
      message = message_of(r);
      if (code != QueueErrc::kDiskFull) {
        ASSERT_TRUE(newly_queued(r)) << message;
      }
    }
    EXPECT_EQ(code, QueueErrc::kDiskFull) << message;
    ASSERT_TRUE(queue->get(1));
    EXPECT_EQ(queue->get(1)->session, "first");
    std::filesystem::remove(mnt + "/filler");
    EXPECT_TRUE(newly_queued(queue->enqueue("after", "CCC-333", model)));  // works again
  }
  auto reopened = open_queue(mnt + "/jobs.sqlite");
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(reopened->list().front().session, "first");
  EXPECT_EQ(reopened->list().back().session, "after");
  reopened.reset();
  ::umount(mnt.c_str());
  cs::testing::remove_tree(dir);
}

}  // namespace

namespace {

int64_t pragma_int(const std::string& db_path, const char* pragma) {
  sqlite3* db = nullptr;
  sqlite3_open(db_path.c_str(), &db);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, pragma, -1, &st, nullptr);
  const int64_t v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -1;
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

TEST_F(JobQueueTest, SlicerEstimatesAreStoredAndCopiedToAReprint) {
  const int64_t id = job_in(JobState::kQueued, "s1");
  EXPECT_EQ(queue_->get(id)->estimated_print_s, 0);  // unknown until sliced
  EXPECT_TRUE(queue_->set_estimates(id, 3723.5, 41.25, 13800));
  const Job job = *queue_->get(id);
  EXPECT_DOUBLE_EQ(job.estimated_print_s, 3723.5);
  EXPECT_DOUBLE_EQ(job.filament_g, 41.25);
  EXPECT_DOUBLE_EQ(job.filament_mm, 13800);
  EXPECT_EQ(code_of(queue_->set_estimates(id, -1, 0, 0)), QueueErrc::kBadInput);
  EXPECT_EQ(code_of(queue_->set_estimates(id, std::nan(""), 0, 0)), QueueErrc::kBadInput);
  EXPECT_EQ(code_of(queue_->set_estimates(9999, 1, 1, 1)), QueueErrc::kNotFound);
  ASSERT_TRUE(queue_->transition(id, JobState::kCancelled));
  const auto again = queue_->reprint(id);
  ASSERT_TRUE(again) << message_of(again);
  EXPECT_DOUBLE_EQ(queue_->get(*again)->estimated_print_s, 3723.5);
  // The jobs ahead, with their estimates, for the ticket.
  const int64_t later = job_in(JobState::kQueued, "s2");
  const std::vector<Job> ahead = queue_->active_jobs_ahead_of(later);
  ASSERT_EQ(ahead.size(), 1u);
  EXPECT_EQ(ahead[0].id, *again);
  EXPECT_DOUBLE_EQ(ahead[0].filament_g, 41.25);
  EXPECT_EQ(queue_->jobs_ahead_of(later), 1);
}

// The build's checks of the toy (report.json's print block) go with the job, and with a reprint
// of it; a job without them says unknown.
TEST_F(JobQueueTest, ToyChecksAreStoredAndCopiedToAReprint) {
  const int64_t id = job_in(JobState::kQueued, "s1");
  EXPECT_FALSE(queue_->get(id)->toy.known());
  EXPECT_LT(queue_->get(id)->toy.tipping_angle_deg, 0);
  ToyChecks toy;
  toy.tipping_angle_deg = 14.2;
  toy.small_parts = {"ear_left", "tail"};
  toy.plinth = true;
  ASSERT_TRUE(queue_->set_toy_checks(id, toy));
  Job job = *queue_->get(id);
  EXPECT_TRUE(job.toy.known());
  EXPECT_DOUBLE_EQ(job.toy.tipping_angle_deg, 14.2);
  EXPECT_EQ(job.toy.small_parts, (std::vector<std::string>{"ear_left", "tail"}));
  EXPECT_TRUE(job.toy.plinth);
  // Refused: nothing changes.
  ToyChecks bad = toy;
  bad.tipping_angle_deg = std::nan("");
  EXPECT_EQ(code_of(queue_->set_toy_checks(id, bad)), QueueErrc::kBadInput);
  bad.tipping_angle_deg = 95;
  EXPECT_EQ(code_of(queue_->set_toy_checks(id, bad)), QueueErrc::kBadInput);
  bad = toy;
  bad.small_parts = {"ear\nleft"};
  EXPECT_EQ(code_of(queue_->set_toy_checks(id, bad)), QueueErrc::kBadInput);
  bad.small_parts = {""};
  EXPECT_EQ(code_of(queue_->set_toy_checks(id, bad)), QueueErrc::kBadInput);
  EXPECT_EQ(code_of(queue_->set_toy_checks(9999, toy)), QueueErrc::kNotFound);
  EXPECT_EQ(queue_->get(id)->toy.small_parts.size(), 2u);
  // A toy that stands alone, with nothing small on it.
  const int64_t other = job_in(JobState::kQueued, "s2");
  ToyChecks sturdy;
  sturdy.tipping_angle_deg = 0;  // a real figure, not unknown
  ASSERT_TRUE(queue_->set_toy_checks(other, sturdy));
  EXPECT_TRUE(queue_->get(other)->toy.known());
  EXPECT_DOUBLE_EQ(queue_->get(other)->toy.tipping_angle_deg, 0);
  EXPECT_TRUE(queue_->get(other)->toy.small_parts.empty());
  EXPECT_FALSE(queue_->get(other)->toy.plinth);

  ASSERT_TRUE(queue_->transition(id, JobState::kCancelled));
  const auto again = queue_->reprint(id);
  ASSERT_TRUE(again) << message_of(again);
  job = *queue_->get(*again);
  EXPECT_DOUBLE_EQ(job.toy.tipping_angle_deg, 14.2);
  EXPECT_EQ(job.toy.small_parts, (std::vector<std::string>{"ear_left", "tail"}));
  EXPECT_TRUE(job.toy.plinth);
  // The list and the queries read them too.
  EXPECT_TRUE(queue_->list().back().toy.plinth);
  EXPECT_TRUE(queue_->next_to_send()->toy.known());
}

// A database as the first release wrote it (no cancel_requested, no estimates, user_version
// 0) opens, keeps its jobs and gets the new columns.
TEST(JobQueueSchema, AnOldDatabaseMigratesInPlace) {
  const std::string dir = cs::testing::make_temp_dir("queue_old");
  const std::string db_path = dir + "/jobs.sqlite";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
    const char* v0 =
        "CREATE TABLE jobs(id INTEGER PRIMARY KEY AUTOINCREMENT,"
        " session TEXT NOT NULL, claim_code TEXT NOT NULL, model_path TEXT NOT NULL,"
        " sha256 TEXT NOT NULL, state TEXT NOT NULL,"
        " printer_job_id INTEGER NOT NULL DEFAULT 0, message TEXT NOT NULL DEFAULT '',"
        " created INTEGER NOT NULL, updated INTEGER NOT NULL,"
        " approved INTEGER NOT NULL DEFAULT 1, reprint_of INTEGER NOT NULL DEFAULT 0);"
        "CREATE TABLE job_events(id INTEGER PRIMARY KEY, job INTEGER NOT NULL,"
        " at INTEGER NOT NULL, from_state TEXT NOT NULL, to_state TEXT NOT NULL,"
        " message TEXT NOT NULL);"
        "INSERT INTO jobs(session, claim_code, model_path, sha256, state, printer_job_id,"
        " message, created, updated) VALUES('old-session', 'K7Q-4M2', '/m.3mf', 'ab', 'printing',"
        " 12, 'at the printer', 100, 200);";
    ASSERT_EQ(sqlite3_exec(db, v0, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  ASSERT_EQ(pragma_int(db_path, "PRAGMA user_version"), 0);
  auto queue = open_queue(db_path);
  ASSERT_NE(queue, nullptr);
  const auto jobs = queue->list();
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].session, "old-session");
  EXPECT_EQ(jobs[0].state, JobState::kPrinting);
  EXPECT_EQ(jobs[0].printer_job_id, 12);
  EXPECT_FALSE(jobs[0].cancel_requested);
  EXPECT_EQ(jobs[0].estimated_print_s, 0);
  EXPECT_TRUE(queue->set_estimates(jobs[0].id, 600, 5, 1700));
  EXPECT_DOUBLE_EQ(queue->get(jobs[0].id)->estimated_print_s, 600);
  EXPECT_FALSE(jobs[0].toy.known());
  ToyChecks toy;
  toy.tipping_angle_deg = 11;
  toy.small_parts = {"antenna"};
  EXPECT_TRUE(queue->set_toy_checks(jobs[0].id, toy));
  queue.reset();
  EXPECT_EQ(pragma_int(db_path, "PRAGMA user_version"), 3);
  // Opening the migrated database again changes nothing.
  queue = open_queue(db_path);
  ASSERT_NE(queue, nullptr);
  EXPECT_DOUBLE_EQ(queue->get(jobs[0].id)->filament_mm, 1700);
  EXPECT_EQ(queue->get(jobs[0].id)->toy.small_parts, (std::vector<std::string>{"antenna"}));
  queue.reset();
  cs::testing::remove_tree(dir);
}

// A database of the estimates release (user_version 2) gets the toy checks' columns, its jobs
// unknown, and keeps its estimates.
TEST(JobQueueSchema, AVersion2DatabaseGetsTheToyChecks) {
  const std::string dir = cs::testing::make_temp_dir("queue_v2");
  const std::string db_path = dir + "/jobs.sqlite";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
    const char* v2 =
        "CREATE TABLE jobs(id INTEGER PRIMARY KEY AUTOINCREMENT,"
        " session TEXT NOT NULL, claim_code TEXT NOT NULL, model_path TEXT NOT NULL,"
        " sha256 TEXT NOT NULL, state TEXT NOT NULL,"
        " printer_job_id INTEGER NOT NULL DEFAULT 0, message TEXT NOT NULL DEFAULT '',"
        " created INTEGER NOT NULL, updated INTEGER NOT NULL,"
        " approved INTEGER NOT NULL DEFAULT 1, reprint_of INTEGER NOT NULL DEFAULT 0,"
        " cancel_requested INTEGER NOT NULL DEFAULT 0,"
        " estimated_print_s REAL NOT NULL DEFAULT 0, filament_g REAL NOT NULL DEFAULT 0,"
        " filament_mm REAL NOT NULL DEFAULT 0);"
        "CREATE TABLE job_events(id INTEGER PRIMARY KEY, job INTEGER NOT NULL,"
        " at INTEGER NOT NULL, from_state TEXT NOT NULL, to_state TEXT NOT NULL,"
        " message TEXT NOT NULL);"
        "INSERT INTO jobs(session, claim_code, model_path, sha256, state, created, updated,"
        " estimated_print_s) VALUES('v2-session', 'K7Q-4M2', '/m.gcode', 'ab', 'queued', 100,"
        " 200, 3600);"
        "PRAGMA user_version=2;";
    ASSERT_EQ(sqlite3_exec(db, v2, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  auto queue = open_queue(db_path);
  ASSERT_NE(queue, nullptr);
  const auto jobs = queue->list();
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_DOUBLE_EQ(jobs[0].estimated_print_s, 3600);
  EXPECT_FALSE(jobs[0].toy.known());
  ToyChecks toy;
  toy.plinth = true;
  EXPECT_TRUE(queue->set_toy_checks(jobs[0].id, toy));
  EXPECT_TRUE(queue->get(jobs[0].id)->toy.plinth);
  queue.reset();
  EXPECT_EQ(pragma_int(db_path, "PRAGMA user_version"), 3);
  cs::testing::remove_tree(dir);
}

}  // namespace
