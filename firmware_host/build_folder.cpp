// pipeline_worker.h: what the kiosk asks of a build from its configuration, and what it reads
// back from a build folder (report.json, slice.json, filament_preview.json).
#include "firmware_host/pipeline_worker.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cs::kiosk {
namespace fs = std::filesystem;

namespace {

// "rrggbb" -> sRGB bytes (zeros when it is not six digits).
std::array<std::uint8_t, 3> parse_hex_srgb(const std::string& s) {
  std::array<std::uint8_t, 3> c{};
  if (s.size() != 6) return c;
  for (int i = 0; i < 3; ++i)
    c[i] = static_cast<std::uint8_t>(std::strtoul(s.substr(2 * i, 2).c_str(), nullptr, 16));
  return c;
}

// DIR/NAME parsed as JSON (discarded when it is not JSON); nullopt and "no NAME in DIR" when the
// file cannot be opened.
std::optional<nlohmann::json> read_json_in(const std::string& out_dir, const char* name,
                                           std::string* error) {
  std::ifstream in(out_dir + "/" + name);
  if (!in) {
    if (error) *error = std::string("no ") + name + " in " + out_dir;
    return std::nullopt;
  }
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str(), nullptr, false);
}

// j[key] when it is a string, else `fallback` (nlohmann's value() throws on another type).
std::string json_string_or(const nlohmann::json& j, const char* key, const char* fallback) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>()
                                                                : std::string(fallback);
}

// A JSON list of part names (non-empty, one line each) into `names`; false if it is not one.
bool part_names(const nlohmann::json& list, std::vector<std::string>* names) {
  if (!list.is_array()) return false;
  for (const nlohmann::json& part : list) {
    if (!part.is_string() || part.get<std::string>().empty() ||
        part.get<std::string>().find('\n') != std::string::npos)
      return false;
    names->push_back(part.get<std::string>());
  }
  return true;
}

}  // namespace

PrintProfileRequest print_profile_request(const KioskConfig& config) {
  PrintProfileRequest r;
  r.printer = printer_profile(config);
  r.icc_profile = config.print_icc_profile;
  r.colour_boost = config.print_colour_boost;
  return r;
}

std::optional<FilamentSliceRequest> filament_slice_request(const KioskConfig& config) {
  if (config.printer_driver != "marlin") return std::nullopt;
  FilamentSliceRequest r;
  r.filaments = config.print_filaments;
  r.slicer = config.print_slicer;
  r.profile_ini = config.print_slicer_profile;
  r.slice_timeout = std::chrono::seconds(config.slice_timeout_s);
  return r;
}

std::string print_document(const KioskConfig& config, const std::string& out_dir) {
  return out_dir + (config.printer_driver == "marlin" ? "/creature.gcode" : "/creature.3mf");
}

std::optional<FilamentPreviewInfo> read_filament_preview_info(const std::string& out_dir,
                                                              std::string* error) {
  const std::optional<nlohmann::json> read = read_json_in(out_dir, "filament_preview.json", error);
  if (!read) return std::nullopt;
  const nlohmann::json& j = *read;
  auto malformed = [&] {
    if (error) *error = out_dir + "/filament_preview.json is malformed";
    return std::nullopt;
  };
  if (j.is_discarded() || !j.is_object() ||
      json_string_or(j, "format", "") != "creatureshop.filament_preview" ||
      !j.contains("filaments") || !j["filaments"].is_array() || !j.contains("panel_px") ||
      !j["panel_px"].is_number_integer() || !j.contains("panel_top") ||
      !j["panel_top"].is_number_integer())
    return malformed();
  FilamentPreviewInfo info;
  const std::int64_t panel_px = j["panel_px"].get<std::int64_t>(),
                     panel_top = j["panel_top"].get<std::int64_t>();
  constexpr std::int64_t kMaxPanelPx = 16384;  // larger than any image the helper writes
  if (panel_px <= 0 || panel_px > kMaxPanelPx || panel_top < 0 || panel_top > kMaxPanelPx)
    return malformed();
  info.panel_px = static_cast<int>(panel_px);
  info.panel_top = static_cast<int>(panel_top);
  info.background = parse_hex_srgb(json_string_or(j, "background", "f5f5f5"));
  for (const nlohmann::json& f : j["filaments"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string() || !f.contains("srgb") ||
        !f["srgb"].is_string() || f["srgb"].get<std::string>().size() != 6)
      return malformed();
    FilamentPreviewInfo::Swatch s;
    s.name = f["name"].get<std::string>();
    s.srgb = parse_hex_srgb(f["srgb"].get<std::string>());
    s.area_share = f.contains("area_share") && f["area_share"].is_number()
                       ? f["area_share"].get<double>()
                       : 0.0;
    info.used.push_back(s);
  }
  if (info.used.empty() || info.used.size() > 5) return malformed();
  return info;
}

std::optional<printer::ToyChecks> read_toy_checks(const std::string& out_dir, std::string* error) {
  const std::optional<nlohmann::json> read = read_json_in(out_dir, "report.json", error);
  if (!read) return std::nullopt;
  const nlohmann::json& j = *read;
  auto malformed = [&](const char* what) {
    if (error) *error = out_dir + "/report.json: " + what;
    return std::nullopt;
  };
  if (j.is_discarded() || !j.is_object()) return malformed("not JSON");
  if (!j.contains("print") || !j["print"].is_object()) return malformed("no print block");
  const nlohmann::json& print = j["print"];
  printer::ToyChecks toy;
  if (!print.contains("tipping_angle_deg") || !print["tipping_angle_deg"].is_number())
    return malformed("print.tipping_angle_deg is not a number");
  toy.tipping_angle_deg = print["tipping_angle_deg"].get<double>();
  if (!std::isfinite(toy.tipping_angle_deg) || toy.tipping_angle_deg < 0 ||
      toy.tipping_angle_deg > 90)
    return malformed("print.tipping_angle_deg is out of range");
  if (print.contains("small_parts") && !part_names(print["small_parts"], &toy.small_parts))
    return malformed("print.small_parts is not a list of part names");
  if (print.contains("base")) {
    const nlohmann::json& base = print["base"];
    if (!base.is_object() || (base.contains("plinth") && !base["plinth"].is_boolean()))
      return malformed("print.base.plinth is not true or false");
    toy.plinth = base.value("plinth", false);
  }
  return toy;
}

std::optional<SliceEstimate> read_slice_estimate(const std::string& out_dir, std::string* error) {
  const std::optional<nlohmann::json> read = read_json_in(out_dir, "slice.json", error);
  if (!read) return std::nullopt;
  const nlohmann::json& j = *read;
  auto number = [&](const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : -1.0;
  };
  if (j.is_discarded() || !j.is_object() ||
      json_string_or(j, "format", "") != "creatureshop.slice" || number("estimated_print_s") < 0 ||
      number("filament_g") < 0 || number("filament_mm") < 0 ||
      json_string_or(j, "gcode", "creature.gcode").find('/') != std::string::npos) {
    if (error) *error = out_dir + "/slice.json is malformed";
    return std::nullopt;
  }
  SliceEstimate e;
  e.print_time_s = number("estimated_print_s");
  e.filament_g = number("filament_g");
  e.filament_mm = number("filament_mm");
  e.tool_changes = static_cast<int>(std::max(0.0, number("tool_changes")));
  e.gcode_path = out_dir + "/" + json_string_or(j, "gcode", "creature.gcode");
  return e;
}

std::optional<FilamentPreview> read_filament_preview(const std::string& out_dir) {
  std::error_code ec;
  const fs::path image = fs::absolute(fs::path(out_dir) / "filament_preview.png", ec);
  if (ec || !fs::exists(image, ec)) return std::nullopt;
  const auto info = read_filament_preview_info(out_dir, nullptr);
  if (!info) return std::nullopt;
  FilamentPreview preview;
  preview.image = image;
  preview.panel_px = info->panel_px;
  preview.panel_top = info->panel_top;
  preview.background = info->background;
  for (const auto& f : info->used) preview.used.push_back({f.name, f.srgb});
  return preview;
}

}  // namespace cs::kiosk
