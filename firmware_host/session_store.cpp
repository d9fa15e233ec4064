#include "firmware_host/session_store.h"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cs::kiosk {
namespace fs = std::filesystem;

std::string new_session_id() {
  unsigned char bytes[16];
  if (getrandom(bytes, sizeof bytes, 0) != sizeof bytes) return {};
  char hex[33];
  for (int i = 0; i < 16; ++i) std::snprintf(hex + 2 * i, 3, "%02x", bytes[i]);
  return std::string(hex, 32);
}

std::string sessions_dir(const std::string& state_dir) { return state_dir + "/sessions"; }
std::string session_dir(const std::string& state_dir, const std::string& id) {
  return sessions_dir(state_dir) + "/" + id;
}

bool write_file_atomic(const std::string& path, const std::string& content, std::string* error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) {
    if (error) *error = "cannot write " + tmp;
    return false;
  }
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n <= 0) {
      ::close(fd);
      ::unlink(tmp.c_str());
      if (error) *error = "short write on " + tmp + " (disk full?)";
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    if (error) *error = "cannot finish " + path;
    return false;
  }
  return true;
}

bool copy_file_atomic(const std::string& from, const std::string& to, std::string* error) {
  std::ifstream in(from, std::ios::binary);
  if (!in) {
    if (error) *error = "cannot read " + from;
    return false;
  }
  std::stringstream data;
  data << in.rdbuf();
  return write_file_atomic(to, data.str(), error);
}

bool save_session(const std::string& state_dir, const SessionRecord& r, std::string* error) {
  const std::string dir = session_dir(state_dir, r.id);
  std::error_code ec;
  fs::create_directories(dir, ec);
  nlohmann::json j = {{"format", "creatureshop.session"},
                      {"version", 1},
                      {"id", r.id},
                      {"state", to_string(r.state)},
                      {"created", r.created},
                      {"updated", r.updated},
                      {"claim_code", r.claim_code},
                      {"job_id", r.job_id ? nlohmann::json(r.job_id) : nlohmann::json(nullptr)}};
  if (r.print_height_mm > 0) j["print_height_mm"] = r.print_height_mm;
  return write_file_atomic(dir + "/autosave.json", j.dump(2) + "\n", error);
}

std::optional<SessionRecord> load_session(const std::string& state_dir, const std::string& id) {
  std::ifstream in(session_dir(state_dir, id) + "/autosave.json");
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("format", "") != "creatureshop.session") return std::nullopt;
  SessionRecord r;
  r.id = j.value("id", "");
  auto state = parse_session_state(j.value("state", ""));
  if (r.id != id || !state) return std::nullopt;
  r.state = *state;
  r.created = j.value("created", int64_t{0});
  r.updated = j.value("updated", int64_t{0});
  r.claim_code = j.value("claim_code", "");
  if (j.contains("job_id") && j["job_id"].is_number_integer())
    r.job_id = j["job_id"].get<int64_t>();
  if (j.contains("print_height_mm") && j["print_height_mm"].is_number())
    r.print_height_mm = j["print_height_mm"].get<double>();
  return r;
}

std::optional<SessionRecord> find_unfinished_session(const std::string& state_dir) {
  std::optional<SessionRecord> best;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(sessions_dir(state_dir), ec)) {
    auto r = load_session(state_dir, entry.path().filename().string());
    if (!r || r->state == SessionState::kAttract || r->state == SessionState::kTicket ||
        r->state == SessionState::kStaff)
      continue;
    if (!best || r->updated > best->updated) best = r;
  }
  return best;
}

int purge_expired_sessions(const std::string& state_dir, int retention_hours, int64_t now,
                           const std::set<std::string>& keep) {
  const int64_t cutoff = now - int64_t{retention_hours} * 3600;
  int purged = 0;
  std::error_code ec;
  std::vector<fs::path> doomed;
  for (const auto& entry : fs::directory_iterator(sessions_dir(state_dir), ec)) {
    if (!entry.is_directory() || keep.count(entry.path().filename().string())) continue;
    int64_t updated = 0;
    if (auto r = load_session(state_dir, entry.path().filename().string())) {
      updated = r->updated;
    } else {
      const auto mtime = fs::last_write_time(entry.path(), ec);
      updated = std::chrono::duration_cast<std::chrono::seconds>(
                    std::chrono::file_clock::to_sys(mtime).time_since_epoch())
                    .count();
    }
    if (updated < cutoff) doomed.push_back(entry.path());
  }
  for (const auto& path : doomed) {
    fs::remove_all(path, ec);
    if (!ec) ++purged;
  }
  return purged;
}

}  // namespace cs::kiosk
