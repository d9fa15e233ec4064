// Session folders (docs/session.md): STATE_DIR/sessions/ID/ with drawing.png,
// annotations.json, autosave.json, build/, ticket.json. Every file is written to a temporary
// name in the same folder and renamed into place.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "session/session_state.h"

namespace cs::kiosk {

struct SessionRecord {
  std::string id;
  SessionState state = SessionState::kAttract;
  int64_t created = 0, updated = 0;
  std::string claim_code;
  int64_t job_id = 0;          // 0 = no print job yet
  double print_height_mm = 0;  // the height the model was built at (build volume), 0 = none
};

std::string new_session_id();  // 32 lowercase hex digits, 128 random bits
std::string sessions_dir(const std::string& state_dir);
std::string session_dir(const std::string& state_dir, const std::string& id);

bool write_file_atomic(const std::string& path, const std::string& content, std::string* error);
bool copy_file_atomic(const std::string& from, const std::string& to, std::string* error);

bool save_session(const std::string& state_dir, const SessionRecord& record, std::string* error);
std::optional<SessionRecord> load_session(const std::string& state_dir, const std::string& id);
// The most recently updated session that was left mid-way (not attract, ticket or staff).
std::optional<SessionRecord> find_unfinished_session(const std::string& state_dir);

// Deletes whole session folders not updated for `retention_hours` (privacy); returns how
// many. Uses autosave.json's `updated`, or the folder's mtime if that is unreadable.
// Sessions in `keep` (a print job still waiting or printing) stay until their job ends.
int purge_expired_sessions(const std::string& state_dir, int retention_hours, int64_t now,
                           const std::set<std::string>& keep = {});

}  // namespace cs::kiosk
