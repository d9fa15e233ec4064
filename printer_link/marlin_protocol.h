// Marlin host protocol, the parts both ends share: G-code cleaning, line numbers with XOR
// checksums (`N<n> <cmd>*<xor>`), and the classification of what the firmware sends back
// (ok, Resend:/rs, busy:, temperature reports, errors). The semantics follow what Marlin
// firmware does and what OctoPrint's serial layer made the de-facto host behaviour.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.h"

namespace cs::printer {

// Strips ';' comments, '(...)' comments and surrounding blanks; empty for a blank line.
std::string clean_gcode_line(std::string_view raw);

// XOR of every byte of `text` (Marlin: the bytes before '*').
uint8_t marlin_checksum(std::string_view text);

// "N<number> <command>*<checksum>", without the newline.
std::string numbered_line(long number, std::string_view command);

// What the firmware receives: a parsed line, as Marlin's serial parser sees it.
struct ReceivedLine {
  bool has_number = false;
  bool has_checksum = false;
  bool checksum_ok = false;
  long number = 0;
  std::string command;  // without "N.. " and "*..", trimmed
};
ReceivedLine parse_received_line(std::string_view line);

// Temperatures from "T:210.0 /210.0 B:60.0 /60.0 @:127" (also after "ok ").
struct TemperatureReport {
  double hotend = 0, hotend_target = 0;
  double bed = 0, bed_target = 0;
  bool has_bed = false;
};

struct MarlinReply {
  enum Kind {
    kOk,           // one command taken (processed or rejected): frees one buffer slot
    kResend,       // "Resend: N" / "rs N": the firmware wants line N again
    kBusy,         // "echo:busy: processing": alive, still working on a long command
    kTemperature,  // an auto or M105 report without ok
    kStart,        // "start": the firmware (re)booted, numbering starts from scratch
    kCommError,    // checksum / line-number complaints: a Resend follows, not fatal
    kFatalError,   // "Error:..." other than communication errors: the printer stopped
    kOther,        // echo:, info lines and anything unknown
  };
  Kind kind = kOther;
  long resend_line = 0;
  std::optional<TemperatureReport> temperature;  // also set on "ok T:..."
  std::string text;                              // the line, trimmed
};
MarlinReply parse_marlin_reply(std::string_view line);

// A G-code file as the streamer sends it: cleaned commands, one per entry.
struct GcodeProgram {
  std::vector<std::string> commands;
  int tool_changes = 0;  // T<n> commands that select another tool than the current one
  std::vector<int> tools_used;
};
GcodeProgram parse_gcode(std::string_view text);
// The error is why the file could not be read.
cs::Expected<GcodeProgram, std::string> load_gcode_file(const std::string& path);

}  // namespace cs::printer
