// The daemon's journal lines (stderr, collected by systemd): session ids, claim codes and job ids
// only, never file contents or anything a child typed.
#pragma once

#include <cstdio>
#include <string>

namespace cs::kiosk {

inline void log_line(const std::string& line) {
  std::fprintf(stderr, "creatureshop-kiosk: %s\n", line.c_str());
}

}  // namespace cs::kiosk
