#include "firmware_host/kiosk_config.h"

#include <cups/cups.h>
#include <sys/random.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace cs::kiosk {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool parse_int(const std::string& v, int lo, int hi, int* out) {
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (errno || end == v.c_str() || *end || n < lo || n > hi) return false;
  *out = static_cast<int>(n);
  return true;
}

bool parse_double(const std::string& v, double lo, double hi, double* out) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end || !std::isfinite(d) || d < lo || d > hi) return false;
  *out = d;
  return true;
}

bool parse_bool(const std::string& v, bool* out) {
  if (v == "true" || v == "yes" || v == "1") return *out = true, true;
  if (v == "false" || v == "no" || v == "0") return *out = false, true;
  return false;
}

std::string hex(const unsigned char* data, std::size_t n) {
  std::string out;
  char b[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", data[i]);
    out += b;
  }
  return out;
}

bool unhex(const std::string& s, std::string* out) {
  if (s.size() % 2) return false;
  out->clear();
  for (std::size_t i = 0; i < s.size(); i += 2) {
    unsigned v = 0;
    if (std::sscanf(s.c_str() + i, "%2x", &v) != 1) return false;
    out->push_back(static_cast<char>(v));
  }
  return true;
}

std::string sha256_hex(const std::string& data) {
  unsigned char hash[32];
  if (cupsHashData("sha2-256", data.data(), data.size(), hash, sizeof hash) != 32) return {};
  return hex(hash, sizeof hash);
}

}  // namespace

bool parse_filament_list(const std::string& text, std::vector<FilamentColour>* out) {
  std::vector<FilamentColour> list;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    item = trim(item);
    const auto colon = item.rfind(':');
    if (colon == std::string::npos || colon == 0) return false;
    FilamentColour f;
    f.name = trim(item.substr(0, colon));
    const std::string colour = trim(item.substr(colon + 1));
    unsigned r, g, b;
    char rest[2];
    // RRGGBB (a '#' would start a comment in kiosk.conf); "#RRGGBB" is taken too.
    const std::size_t hex_at = !colour.empty() && colour[0] == '#' ? 1 : 0;
    if (colour.size() != hex_at + 6 ||
        colour.find_first_not_of("0123456789abcdefABCDEF", hex_at) != std::string::npos ||
        std::sscanf(colour.c_str() + hex_at, "%2x%2x%2x%1s", &r, &g, &b, rest) != 3)
      return false;
    f.srgb = {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
              static_cast<std::uint8_t>(b)};
    list.push_back(std::move(f));
  }
  if (list.size() < 2 || list.size() > 5) return false;
  *out = std::move(list);
  return true;
}

std::vector<std::string> parse_kiosk_config(const std::string& text, const std::string& file,
                                            KioskConfig* c) {
  using Setter = std::function<bool(const std::string&)>;
  auto integer = [](int* field, int lo, int hi) -> Setter {
    return [=](const std::string& v) { return parse_int(v, lo, hi, field); };
  };
  auto real = [](double* field, double lo, double hi) -> Setter {
    return [=](const std::string& v) { return parse_double(v, lo, hi, field); };
  };
  auto string = [](std::string* field) -> Setter {
    return [=](const std::string& v) { return *field = v, true; };
  };
  auto one_of = [](std::string* field, std::vector<std::string> allowed) -> Setter {
    return [=](const std::string& v) {
      for (const auto& a : allowed)
        if (v == a) return *field = v, true;
      return false;
    };
  };
  const std::map<std::string, Setter> keys = {
      {"screen.width_px", integer(&c->screen_width_px, 320, 16384)},
      {"screen.height_px", integer(&c->screen_height_px, 240, 16384)},
      {"screen.width_mm", real(&c->screen_width_mm, 50, 5000)},
      {"screen.height_mm", real(&c->screen_height_mm, 50, 5000)},
      {"timeouts.idle_s", integer(&c->idle_timeout_s, 5, 86400)},
      {"timeouts.build_s", integer(&c->build_timeout_s, 5, 86400)},
      {"timeouts.ticket_s", integer(&c->ticket_timeout_s, 1, 86400)},
      {"printer.backend", one_of(&c->printer_backend, {"libusb", "fake"})},
      {"printer.driver", one_of(&c->printer_driver, {"ipp", "marlin"})},
      {"printer.usb_id",
       [c](const std::string& v) {
         unsigned a, b;
         char rest[2];
         if (!v.empty() && std::sscanf(v.c_str(), "%4x:%4x%1s", &a, &b, rest) < 2) return false;
         c->printer_usb_id = v;
         return true;
       }},
      {"printer.fake_options", string(&c->printer_fake_options)},
      {"printer.build_volume_mm",
       [c](const std::string& v) {
         double x = 0, y = 0, z = 0;
         char rest[2];
         if (std::sscanf(v.c_str(), "%lf , %lf , %lf %1s", &x, &y, &z, rest) != 3) return false;
         for (double d : {x, y, z})
           if (!std::isfinite(d) || d < 1 || d > 5000) return false;
         c->printer_build_volume_mm[0] = x;
         c->printer_build_volume_mm[1] = y;
         c->printer_build_volume_mm[2] = z;
         return true;
       }},
      {"print.height_mm", real(&c->print_height_mm, 60, 100)},
      {"print.min_height_mm", real(&c->print_min_height_mm, 60, 100)},
      {"print.daily_cap", integer(&c->print_daily_cap, 0, 100000)},
      {"print.staff_approval",
       [c](const std::string& v) { return parse_bool(v, &c->print_staff_approval); }},
      {"print.minutes_per_job", integer(&c->print_minutes_per_job, 1, 10000)},
      {"print.filaments",
       [c](const std::string& v) { return parse_filament_list(v, &c->print_filaments); }},
      {"print.slicer", string(&c->print_slicer)},
      {"print.slicer_profile", string(&c->print_slicer_profile)},
      {"timeouts.slice_s", integer(&c->slice_timeout_s, 5, 86400)},
      // Empty: back to the default (the profile of printer.driver, the profile's boost).
      {"print.profile",
       [c](const std::string& v) {
         const std::optional<PrinterProfile> p = parse_printer_profile(v);
         if (!v.empty() && !p) return false;
         c->print_profile = p;
         return true;
       }},
      {"print.icc_profile",
       [c](const std::string& v) {
         if (!v.empty() && v.front() != '/') return false;  // an absolute path, as the daemon's
         c->print_icc_profile = v;                          // working directory is not fixed
         return true;
       }},
      {"print.colour_boost",
       [c](const std::string& v) {
         double boost = 0;
         if (!v.empty() && !parse_double(v, 0, 1, &boost)) return false;
         c->print_colour_boost = v.empty() ? std::nullopt : std::optional<double>(boost);
         return true;
       }},
      {"staff.pin_hash",
       [c](const std::string& v) {
         if (!v.empty() && v.rfind("sha256:", 0) != 0) return false;
         c->staff_pin_hash = v;
         return true;
       }},
      {"retention.hours", integer(&c->retention_hours, 1, 24 * 365)},
      {"pipeline.command", string(&c->pipeline_command)},
      {"pipeline.threads", integer(&c->pipeline_threads, 1, 256)},
      {"camera.backend", one_of(&c->camera_backend, {"libcamera", "v4l2", "file"})},
      {"camera.device", string(&c->camera_device)},
      {"camera.calibration", string(&c->camera_calibration)},
      {"ui.backend", one_of(&c->ui_backend, {"touch", "script"})},
      // Backend names of touch_ui/gl's registries: an unknown one fails when the UI starts.
      {"ui.display", [c](const std::string& v) { return !v.empty() && (c->ui_display = v, true); }},
      {"ui.input", [c](const std::string& v) { return !v.empty() && (c->ui_input = v, true); }},
      {"state_dir", string(&c->state_dir)},
  };
  std::vector<std::string> problems;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = file + ":" + std::to_string(n) + ": ";
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      problems.push_back(where + "expected `key = value`");
      continue;
    }
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    auto it = keys.find(key);
    if (it == keys.end()) {
      problems.push_back(where + "unknown key `" + key + "`");
      continue;
    }
    if (!it->second(value))
      problems.push_back(where + "bad value for `" + key + "`, keeping the default");
  }
  return problems;
}

PrinterProfile printer_profile(const KioskConfig& config) {
  if (config.print_profile) return *config.print_profile;
  return config.printer_driver == "marlin" ? PrinterProfile::kFdm : PrinterProfile::kPolyjet;
}

std::vector<std::string> load_kiosk_config(const std::string& path, KioskConfig* config) {
  std::ifstream in(path);
  if (!in) return {path + ": cannot read, using defaults"};
  std::stringstream text;
  text << in.rdbuf();
  return parse_kiosk_config(text.str(), path, config);
}

std::string hash_staff_pin(const std::string& pin) {
  unsigned char salt[16];
  if (getrandom(salt, sizeof salt, 0) != sizeof salt) return {};
  const std::string salt_bytes(reinterpret_cast<char*>(salt), sizeof salt);
  return "sha256:" + hex(salt, sizeof salt) + ":" + sha256_hex(salt_bytes + pin);
}

bool verify_staff_pin(const std::string& stored, const std::string& pin) {
  if (stored.rfind("sha256:", 0) != 0) return false;
  const auto colon = stored.find(':', 7);
  if (colon == std::string::npos) return false;
  std::string salt;
  if (!unhex(stored.substr(7, colon - 7), &salt)) return false;
  const std::string want = stored.substr(colon + 1);
  const std::string got = sha256_hex(salt + pin);
  if (got.size() != want.size() || got.empty()) return false;
  unsigned diff = 0;  // constant time: the PIN is short, do not leak how much matched
  for (std::size_t i = 0; i < got.size(); ++i) diff |= static_cast<unsigned>(got[i] ^ want[i]);
  return diff == 0;
}

}  // namespace cs::kiosk
