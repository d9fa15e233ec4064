#include "printer_link/marlin_protocol.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace cs::printer {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool starts_with_ci(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) !=
        std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

std::optional<long> leading_long(std::string_view s) {
  s = trim(s);
  long value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end == s.data()) return std::nullopt;
  return value;
}

// Value after `key` (e.g. "T:") up to the next blank, or nullopt.
std::optional<double> field(std::string_view s, std::string_view key, std::size_t* after) {
  std::size_t pos = 0;
  while ((pos = s.find(key, pos)) != std::string_view::npos) {
    if (pos == 0 || s[pos - 1] == ' ') break;
    ++pos;
  }
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string number(s.substr(pos + key.size(), 16));
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (end == number.c_str()) return std::nullopt;
  if (after) *after = pos + key.size() + static_cast<std::size_t>(end - number.c_str());
  return v;
}

// "/210.0" right after a temperature.
double target_after(std::string_view s, std::size_t at) {
  s = s.substr(at);
  s = trim(s);
  if (s.empty() || s.front() != '/') return 0;
  return std::strtod(std::string(s.substr(1, 16)).c_str(), nullptr);
}

std::optional<TemperatureReport> parse_temperature(std::string_view s) {
  std::size_t after = 0;
  auto hotend = field(s, "T:", &after);
  if (!hotend) hotend = field(s, "T0:", &after);
  if (!hotend) return std::nullopt;
  TemperatureReport t;
  t.hotend = *hotend;
  t.hotend_target = target_after(s, after);
  if (auto bed = field(s, "B:", &after)) {
    t.has_bed = true;
    t.bed = *bed;
    t.bed_target = target_after(s, after);
  }
  return t;
}

}  // namespace

std::string clean_gcode_line(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  bool in_paren = false;
  for (char c : raw) {
    if (in_paren) {
      if (c == ')') in_paren = false;
      continue;
    }
    if (c == ';') break;
    if (c == '(') {
      in_paren = true;
      continue;
    }
    if (c == '\r' || c == '\n') continue;
    out.push_back(c);
  }
  return std::string(trim(out));
}

uint8_t marlin_checksum(std::string_view text) {
  uint8_t x = 0;
  for (char c : text) x ^= static_cast<uint8_t>(c);
  return x;
}

std::string numbered_line(long number, std::string_view command) {
  std::string line = "N" + std::to_string(number) + " ";
  line.append(command);
  const uint8_t cs = marlin_checksum(line);
  line += '*';
  line += std::to_string(cs);
  return line;
}

ReceivedLine parse_received_line(std::string_view line) {
  ReceivedLine r;
  line = trim(line);
  std::string_view body = line;
  const std::size_t star = line.rfind('*');
  if (star != std::string_view::npos) {
    r.has_checksum = true;
    body = line.substr(0, star);
    const auto sent = leading_long(line.substr(star + 1));
    r.checksum_ok = sent && *sent == marlin_checksum(body);
  }
  std::string_view rest = body;
  if (!rest.empty() && (rest.front() == 'N' || rest.front() == 'n')) {
    std::size_t i = 1;
    while (i < rest.size() && (std::isdigit(static_cast<unsigned char>(rest[i])) || rest[i] == '-'))
      ++i;
    if (auto n = leading_long(rest.substr(1, i - 1))) {
      r.has_number = true;
      r.number = *n;
      rest = rest.substr(i);
    }
  }
  r.command = std::string(trim(rest));
  return r;
}

MarlinReply parse_marlin_reply(std::string_view raw) {
  MarlinReply r;
  const std::string_view line = trim(raw);
  r.text = std::string(line);
  if (starts_with_ci(line, "ok")) {
    r.kind = MarlinReply::kOk;
    r.temperature = parse_temperature(line);
    return r;
  }
  if (starts_with_ci(line, "resend:") || starts_with_ci(line, "rs ") ||
      starts_with_ci(line, "rs:")) {
    std::string_view rest = line.substr(line[2] == ' ' || line[2] == ':' ? 3 : 7);
    rest = trim(rest);
    if (!rest.empty() && (rest.front() == 'N' || rest.front() == 'n')) rest.remove_prefix(1);
    if (auto n = leading_long(rest)) {
      r.kind = MarlinReply::kResend;
      r.resend_line = *n;
    }
    return r;
  }
  if (line.find("busy:") != std::string_view::npos) {
    r.kind = MarlinReply::kBusy;
    return r;
  }
  if (line == "start") {
    r.kind = MarlinReply::kStart;
    return r;
  }
  if (starts_with_ci(line, "error:") || starts_with_ci(line, "!!")) {
    // Communication complaints are followed by a resend request; the rest stop the printer.
    const std::string lower = [&] {
      std::string s(line);
      std::transform(s.begin(), s.end(), s.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      return s;
    }();
    const bool comm = lower.find("checksum") != std::string::npos ||
                      lower.find("line number") != std::string::npos ||
                      lower.find("format error") != std::string::npos ||
                      lower.find("expected line") != std::string::npos;
    r.kind = comm ? MarlinReply::kCommError : MarlinReply::kFatalError;
    return r;
  }
  if (auto t = parse_temperature(line)) {
    r.kind = MarlinReply::kTemperature;
    r.temperature = t;
    return r;
  }
  return r;
}

GcodeProgram parse_gcode(std::string_view text) {
  GcodeProgram program;
  std::set<int> tools;
  int current_tool = -1;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string cmd = clean_gcode_line(text.substr(start, end - start));
    start = end + 1;
    if (cmd.empty()) continue;
    if ((cmd[0] == 'T' || cmd[0] == 't') && cmd.size() > 1 &&
        std::isdigit(static_cast<unsigned char>(cmd[1]))) {
      const int tool = std::atoi(cmd.c_str() + 1);
      if (current_tool >= 0 && tool != current_tool) ++program.tool_changes;
      current_tool = tool;
      tools.insert(tool);
    }
    program.commands.push_back(std::move(cmd));
    if (end == text.size()) break;
  }
  program.tools_used.assign(tools.begin(), tools.end());
  return program;
}

cs::Expected<GcodeProgram, std::string> load_gcode_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return cs::Unexpected("cannot open G-code file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return cs::Unexpected("cannot read G-code file " + path);
  return parse_gcode(text.str());
}

}  // namespace cs::printer
