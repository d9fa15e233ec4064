// Annotation file, version 1: parsing, validation and writing (shared/contracts/annotations.md).
//
// The validator walks the JSON document once, records one Problem per broken rule (with the JSON
// path of the offending value) and only hands out Annotations when there is none. Nothing in
// here may throw out of the public functions or abort, whatever the bytes: every input comes
// from a file a child's session produced or a user edited.
#include "pipeline/io/annotations.h"

#include "pipeline/core/polygon.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace cs {
namespace {

using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// Limits of the contract.
constexpr std::int64_t kMinImageSize = 16;
constexpr std::int64_t kMaxImageSize = 16384;
constexpr std::size_t kMaxParts = 64;
constexpr std::size_t kMinOutlinePoints = 3;
constexpr std::size_t kMaxOutlinePoints = 4096;
constexpr std::size_t kMaxNameLength = 32;
constexpr double kMinOutlineArea = 16.0;   // px^2
constexpr double kMidlineTolerance = 2.0;  // px
constexpr double kMinThickness = 0.05;
constexpr double kMaxThickness = 20.0;
constexpr double kMaxAngleDeg = 85.0;
// Limits of this reader, so that no input can exhaust memory, stack or patience.
constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxDepth = 64;
constexpr std::size_t kMaxProblems = 200;
// The contract sets no bound on these; a reader bound keeps the point-in-outline tests
// (each linear in the outline) from running for minutes on a hostile 64 MiB file.
constexpr std::size_t kMaxMidlinePoints = 4096;
constexpr std::size_t kMaxLandmarkPairs = 4096;
// Coordinates beyond this (px) are not measured (the products in the predicates overflow).
constexpr double kMaxMeasurable = 1e9;
// Overlap below this (px^2) is numerical noise of polygons that merely touch.
constexpr double kMinOverlapArea = 1e-6;

constexpr const char* kFormat = "creatureshop.annotations";

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string point_text(const Point2& p) {
  // Built by append: GCC 12 raises a false -Wrestrict on "literal" + std::string at -O3.
  std::string s = "(";
  s.append(num(p.x())).append(", ").append(num(p.y())).append(")");
  return s;
}

// A user-supplied string for a one-line message: JSON-quoted (so control characters are
// escaped) and shortened.
std::string quote(const std::string& s) {
  constexpr std::size_t kMax = 40;
  const bool cut = s.size() > kMax;
  std::string q =
      json(cut ? s.substr(0, kMax) : s).dump(-1, ' ', true, json::error_handler_t::replace);
  return cut ? q + "..." : q;
}

bool plain_key(const std::string& k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string child(const std::string& path, const std::string& key) {
  if (!plain_key(key)) return path + "[" + quote(key) + "]";
  return path.empty() ? key : path + "." + key;
}

std::string index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

bool valid_name(const std::string& s) { return s.size() <= kMaxNameLength && plain_key(s); }

// Thrown (and caught in parse_annotations) when the document nests deeper than kMaxDepth.
struct TooDeep {};

// Tracks where the parser is, to report duplicate keys (which nlohmann would silently collapse
// to the last one) with their path, to name the value a number overflow happened in, and to
// stop absurd nesting early. The parser copies its callback, so the state lives outside.
class ParseTracker {
 public:
  struct Frame {
    bool object;
    std::string key;
    std::size_t index;
    std::set<std::string> keys;
  };
  struct State {
    std::vector<Frame> frames;
    std::vector<Problem> duplicates;
  };

  explicit ParseTracker(State& state) : frames_(state.frames), out_(state.duplicates) {}

  // The path of the value the parser is reading now.
  static std::string path(const std::vector<Frame>& frames) {
    std::string p;
    for (const Frame& f : frames) p = f.object ? child(p, f.key) : index(p, f.index);
    return p;
  }

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (frames_.size() >= kMaxDepth) throw TooDeep{};
        frames_.push_back({event == json::parse_event_t::object_start, {}, 0, {}});
        break;
      case json::parse_event_t::key: {
        if (frames_.empty()) break;
        Frame& top = frames_.back();
        top.key = parsed.is_string() ? parsed.get<std::string>() : std::string();
        if (!top.keys.insert(top.key).second) out_.push_back({path(frames_), "duplicate key"});
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        next_element();
        break;
      case json::parse_event_t::value:
        next_element();
        break;
    }
    return true;
  }

 private:
  void next_element() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }

  std::vector<Frame>& frames_;
  std::vector<Problem>& out_;
};

// The parser's message without its "[json.exception...] " prefix, printable ASCII only.
std::string parse_error_text(const std::string& what) {
  std::string text = what;
  const auto bracket = text.find("] ");
  if (text.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
    text = text.substr(bracket + 2);
  if (text.size() > 200) text = text.substr(0, 200) + "...";
  for (char& c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) c = '?';
  }
  return text;
}

const json* find_key(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// Everything the validator knows about one part while checking relations between parts.
struct PartState {
  PartAnnotation part;
  bool is_object = false;
  bool name_ok = false;
  bool outline_ok = false;  // simple, large enough: safe for containment and overlap
  bool attach_given = false;
  bool mirror_given = false;
};

class Validator {
 public:
  explicit Validator(const AnnotationLoadOptions& options) : options_(options) {}

  std::optional<Annotations> run(std::string_view text) {
    if (text.size() > kMaxFileBytes) {
      add("", "file is larger than 64 MiB");
      return std::nullopt;
    }
    json root;
    ParseTracker::State state;
    try {
      root = json::parse(text.begin(), text.end(), ParseTracker(state));
      for (Problem& p : state.duplicates) add(std::move(p.path), std::move(p.message));
    } catch (const json::out_of_range&) {
      // The lexer refuses numbers beyond the range of a double (1e400): name where it was.
      add(ParseTracker::path(state.frames), "must be a finite number (out of range)");
      return std::nullopt;
    } catch (const json::exception& e) {
      add("", "not valid JSON: " + parse_error_text(e.what()));
      return std::nullopt;
    } catch (const TooDeep&) {
      add("", "not valid JSON: nested deeper than " + std::to_string(kMaxDepth) + " levels");
      return std::nullopt;
    }
    if (!root.is_object()) {
      add("", std::string("must be a JSON object, not ") + root.type_name());
      return std::nullopt;
    }
    Annotations result;
    check_keys(root, "", {"format", "version", "image", "parts"});
    check_format(root);
    check_version(root);
    check_image(root, result);
    check_parts(root, result);
    if (!problems_.empty()) return std::nullopt;
    return result;
  }

  std::vector<Problem> finish() {
    if (dropped_ > 0)
      problems_.push_back({"", "and " + std::to_string(dropped_) + " more problems not listed"});
    return std::move(problems_);
  }

  void add(std::string path, std::string message) {
    if (problems_.size() < kMaxProblems) {
      problems_.push_back({std::move(path), std::move(message)});
    } else {
      ++dropped_;
    }
  }

 private:
  // ---- typed readers: each reports its own problem and returns nullopt on failure ----

  void type_problem(const std::string& path, const char* expected, const json& j) {
    add(path, std::string("must be ") + expected + ", not " + j.type_name());
  }

  std::optional<double> number(const json& j, const std::string& path) {
    if (!j.is_number()) {
      type_problem(path, "a number", j);
      return std::nullopt;
    }
    const double v = j.get<double>();
    if (!std::isfinite(v)) {
      add(path, "must be a finite number");
      return std::nullopt;
    }
    return v;
  }

  std::optional<double> number_in(const json& j, const std::string& path, double lo, double hi) {
    const auto v = number(j, path);
    if (!v) return std::nullopt;
    if (*v < lo || *v > hi) {
      add(path, "must be " + num(lo) + " to " + num(hi) + ", not " + num(*v));
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::int64_t> integer_in(const json& j, const std::string& path, std::int64_t lo,
                                         std::int64_t hi) {
    if (!j.is_number()) {
      type_problem(path, "an integer", j);
      return std::nullopt;
    }
    if (!j.is_number_integer()) {
      add(path, "must be an integer, not " + num(j.get<double>()));
      return std::nullopt;
    }
    bool in_range;
    std::string text;
    std::int64_t value = 0;
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      in_range = u >= static_cast<std::uint64_t>(std::max<std::int64_t>(lo, 0)) &&
                 u <= static_cast<std::uint64_t>(std::max<std::int64_t>(hi, 0)) && hi >= 0;
      value = in_range ? static_cast<std::int64_t>(u) : 0;
      text = std::to_string(u);
    } else {
      value = j.get<std::int64_t>();
      in_range = value >= lo && value <= hi;
      text = std::to_string(value);
    }
    if (!in_range) {
      add(path, "must be " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " + text);
      return std::nullopt;
    }
    return value;
  }

  const std::string* string(const json& j, const std::string& path) {
    if (!j.is_string()) {
      type_problem(path, "a string", j);
      return nullptr;
    }
    return j.get_ptr<const std::string*>();
  }

  std::optional<Point2> point(const json& j, const std::string& path) {
    if (!j.is_array() || j.size() != 2) {
      if (j.is_array()) {
        add(path, "must be a point [u, v], not an array of " + std::to_string(j.size()));
      } else {
        type_problem(path, "a point [u, v]", j);
      }
      return std::nullopt;
    }
    const auto u = number(j[0], index(path, 0));
    const auto v = number(j[1], index(path, 1));
    if (!u || !v) return std::nullopt;
    return Point2(*u, *v);
  }

  std::optional<std::vector<Point2>> points(const json& j, const std::string& path) {
    if (!j.is_array()) {
      type_problem(path, "an array of points [u, v]", j);
      return std::nullopt;
    }
    std::vector<Point2> out;
    out.reserve(j.size());
    bool ok = true;
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto p = point(j[i], index(path, i));
      if (p) {
        out.push_back(*p);
      } else {
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return out;
  }

  void check_keys(const json& object, const std::string& path,
                  std::initializer_list<const char*> known) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      const std::string& key = it.key();
      if (key.rfind("x-", 0) == 0) continue;
      if (std::any_of(known.begin(), known.end(), [&key](const char* k) { return key == k; }))
        continue;
      add(child(path, key), "unknown key (extensions must be named \"x-...\")");
    }
  }

  // ---- the document ----

  void check_format(const json& root) {
    const json* format = find_key(root, "format");
    if (!format) {
      add("format", "missing (must be \"" + std::string(kFormat) + "\")");
      return;
    }
    const std::string* s = string(*format, "format");
    if (s && *s != kFormat)
      add("format", "must be \"" + std::string(kFormat) + "\", not " + quote(*s));
  }

  void check_version(const json& root) {
    const json* version = find_key(root, "version");
    if (!version) {
      add("version", "missing (must be 1)");
      return;
    }
    if (!version->is_number_integer()) {
      if (version->is_number()) {
        add("version", "must be the integer 1, not " + num(version->get<double>()));
      } else {
        type_problem("version", "the integer 1", *version);
      }
      return;
    }
    const bool one = version->is_number_unsigned() ? version->get<std::uint64_t>() == 1
                                                   : version->get<std::int64_t>() == 1;
    if (!one) add("version", "unsupported version " + version->dump() + " (this reader knows 1)");
  }

  void check_image(const json& root, Annotations& result) {
    const json* image = find_key(root, "image");
    if (!image) {
      add("image", "missing (must be {\"width\": W, \"height\": H})");
      return;
    }
    if (!image->is_object()) {
      type_problem("image", "an object {\"width\": W, \"height\": H}", *image);
      return;
    }
    check_keys(*image, "image", {"width", "height"});
    const char* names[2] = {"width", "height"};
    std::optional<std::int64_t> size[2];
    for (int k = 0; k < 2; ++k) {
      const std::string path = std::string("image.") + names[k];
      const json* v = find_key(*image, names[k]);
      if (!v) {
        add(path, "missing");
        continue;
      }
      size[k] = integer_in(*v, path, kMinImageSize, kMaxImageSize);
      if (size[k] && options_.drawing_size) {
        const int expected = (*options_.drawing_size)[k];
        if (*size[k] != expected) {
          add(path, "is " + std::to_string(*size[k]) + " but the drawing is " +
                        std::to_string(expected) + " px " + (k == 0 ? "wide" : "high"));
          size[k].reset();
        }
      }
    }
    if (size[0] && size[1]) {
      result.width = static_cast<int>(*size[0]);
      result.height = static_cast<int>(*size[1]);
      image_width_ = result.width;
      image_height_ = result.height;
      image_known_ = true;
    }
  }

  void check_parts(const json& root, Annotations& result) {
    const json* parts = find_key(root, "parts");
    if (!parts) {
      add("parts", "missing (must be an array of 1 to 64 parts)");
      return;
    }
    if (!parts->is_array()) {
      type_problem("parts", "an array of parts", *parts);
      return;
    }
    if (parts->empty()) add("parts", "must hold at least one part");
    // Beyond the limit only the first 64 parts are checked, which bounds the work on any file.
    if (parts->size() > kMaxParts) {
      add("parts", "holds " + std::to_string(parts->size()) +
                       " parts; at most 64 are allowed (parts after parts[63] are not checked)");
    }
    std::vector<PartState> states(std::min(parts->size(), kMaxParts));
    for (std::size_t i = 0; i < states.size(); ++i)
      check_part((*parts)[i], index("parts", i), states[i]);
    check_relations(states);

    for (PartState& s : states) result.parts.push_back(std::move(s.part));
  }

  // ---- one part, on its own ----

  void check_part(const json& j, const std::string& path, PartState& s) {
    if (!j.is_object()) {
      type_problem(path, "an object", j);
      return;
    }
    s.is_object = true;
    PartAnnotation& part = s.part;
    check_keys(j, path,
               {"name", "outline", "symmetry", "landmarks", "midline", "thickness", "depth_offset",
                "attach_to", "mirror_of"});

    if (const json* name = find_key(j, "name")) {
      if (const std::string* n = string(*name, child(path, "name"))) {
        if (valid_name(*n)) {
          part.name = *n;
          s.name_ok = true;
        } else {
          add(child(path, "name"), quote(*n) + " is not a valid name (1 to 32 of A-Z a-z 0-9 _ -)");
        }
      }
    } else {
      add(child(path, "name"), "missing");
    }

    check_outline(j, path, s);

    // symmetry needs to know about landmarks; both are checked after the outline.
    const json* landmarks = find_key(j, "landmarks");
    if (landmarks) check_landmarks(*landmarks, child(path, "landmarks"), s);

    if (const json* symmetry = find_key(j, "symmetry")) {
      const std::string spath = child(path, "symmetry");
      if (symmetry->is_string() && symmetry->get_ref<const std::string&>() == "auto") {
        part.symmetry.kind = SymmetryAnnotation::Kind::kAuto;
        if (!landmarks || (landmarks->is_array() && landmarks->empty()))
          add(spath, "\"auto\" needs at least one landmark pair");
      } else if (symmetry->is_object()) {
        check_symmetry(*symmetry, spath, part.symmetry);
      } else {
        add(spath, "must be {\"direction\": [du, dv], \"angle_deg\": a} or \"auto\", not " +
                       (symmetry->is_string() ? quote(symmetry->get<std::string>())
                                              : std::string(symmetry->type_name())));
      }
    }

    if (const json* midline = find_key(j, "midline"))
      check_midline(*midline, child(path, "midline"), s);

    if (const json* thickness = find_key(j, "thickness")) {
      if (auto v = number_in(*thickness, child(path, "thickness"), kMinThickness, kMaxThickness))
        part.thickness = *v;
    }
    if (const json* depth = find_key(j, "depth_offset")) {
      if (auto v = number(*depth, child(path, "depth_offset"))) part.depth_offset = *v;
    }
    if (const json* attach = find_key(j, "attach_to")) {
      s.attach_given = true;
      if (const std::string* v = string(*attach, child(path, "attach_to"))) part.attach_to = *v;
    }
    if (const json* mirror = find_key(j, "mirror_of")) {
      s.mirror_given = true;
      if (const std::string* v = string(*mirror, child(path, "mirror_of"))) part.mirror_of = *v;
    }
  }

  void check_outline(const json& j, const std::string& path, PartState& s) {
    const std::string opath = child(path, "outline");
    const json* outline = find_key(j, "outline");
    if (!outline) {
      add(opath, "missing");
      return;
    }
    auto pts = points(*outline, opath);
    if (!pts) return;
    if (pts->size() < kMinOutlinePoints || pts->size() > kMaxOutlinePoints) {
      add(opath, "has " + std::to_string(pts->size()) + " points; an outline needs 3 to 4096");
      return;
    }
    s.part.outline = std::move(*pts);
    const auto& outline_pts = s.part.outline;
    if (image_known_) check_inside_image(outline_pts, opath);
    // Far outside any image the geometric predicates would overflow and report nonsense; such
    // points are an error already (or the image size is, and with it the whole file).
    const bool measurable =
        std::all_of(outline_pts.begin(), outline_pts.end(), [](const Point2& p) {
          return std::abs(p.x()) <= kMaxMeasurable && std::abs(p.y()) <= kMaxMeasurable;
        });
    if (!measurable) return;
    if (const auto hit = polygon::find_self_intersection(outline_pts)) {
      add(opath, "polygon intersects itself between points " + std::to_string(hit->first) +
                     " and " + std::to_string(hit->second));
      return;
    }
    const double area = std::abs(polygon::signed_area(outline_pts));
    if (area < kMinOutlineArea) {
      add(opath, "encloses " + num(area) + " px^2; at least 16 px^2 is required");
      return;
    }
    s.outline_ok = true;
  }

  // One problem for all points of a list outside the image, at the first of them.
  void check_inside_image(const std::vector<Point2>& pts, const std::string& path) {
    std::size_t outside = 0, first = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!inside_image(pts[i])) {
        if (outside++ == 0) first = i;
      }
    }
    if (outside == 0) return;
    std::string message = "point " + point_text(pts[first]) + " lies outside the " +
                          std::to_string(image_width_) + " x " + std::to_string(image_height_) +
                          " image";
    if (outside > 1) message += " (" + std::to_string(outside) + " points do)";
    add(index(path, first), message);
  }

  bool inside_image(const Point2& p) const {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= image_width_ && p.y() <= image_height_;
  }

  void check_symmetry(const json& j, const std::string& path, SymmetryAnnotation& out) {
    check_keys(j, path, {"direction", "angle_deg"});
    bool ok = true;
    const json* direction = find_key(j, "direction");
    if (!direction) {
      add(child(path, "direction"), "missing");
      ok = false;
    } else if (auto d = point(*direction, child(path, "direction"))) {
      if (std::hypot(d->x(), d->y()) > 0) {
        out.direction = *d;
      } else {
        add(child(path, "direction"), "must not be zero");
        ok = false;
      }
    } else {
      ok = false;
    }
    const json* angle = find_key(j, "angle_deg");
    if (!angle) {
      add(child(path, "angle_deg"), "missing");
      ok = false;
    } else if (auto a = number_in(*angle, child(path, "angle_deg"), 0.0, kMaxAngleDeg)) {
      out.angle_deg = *a;
    } else {
      ok = false;
    }
    if (ok) out.kind = SymmetryAnnotation::Kind::kExplicit;
  }

  void check_landmarks(const json& j, const std::string& path, PartState& s) {
    if (!j.is_array()) {
      type_problem(path, "an array of point pairs [[u, v], [u, v]]", j);
      return;
    }
    if (j.size() > kMaxLandmarkPairs) {
      add(path, "has " + std::to_string(j.size()) + " pairs; this reader takes at most 4096");
      return;
    }
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string ppath = index(path, k);
      const json& pair = j[k];
      if (!pair.is_array() || pair.size() != 2) {
        if (pair.is_array()) {
          add(ppath, "must be a pair of points [[u, v], [u, v]], not an array of " +
                         std::to_string(pair.size()));
        } else {
          type_problem(ppath, "a pair of points [[u, v], [u, v]]", pair);
        }
        continue;
      }
      const auto a = point(pair[0], index(ppath, 0));
      const auto b = point(pair[1], index(ppath, 1));
      if (!a || !b) continue;
      if (*a == *b) add(ppath, "the two points of a pair must be distinct");
      if (s.outline_ok) {
        if (!polygon::contains(s.part.outline, *a))
          add(index(ppath, 0), "landmark " + point_text(*a) + " lies outside the outline");
        if (!polygon::contains(s.part.outline, *b))
          add(index(ppath, 1), "landmark " + point_text(*b) + " lies outside the outline");
      }
      s.part.landmarks.push_back({*a, *b});
    }
  }

  void check_midline(const json& j, const std::string& path, PartState& s) {
    auto pts = points(j, path);
    if (!pts) return;
    if (pts->size() < 2) {
      add(path, "has " + std::to_string(pts->size()) + " points; a midline needs at least 2");
      return;
    }
    if (pts->size() > kMaxMidlinePoints) {
      add(path, "has " + std::to_string(pts->size()) + " points; this reader takes at most 4096");
      return;
    }
    if (s.outline_ok) {
      const auto& outline = s.part.outline;
      for (std::size_t k = 0; k < pts->size(); ++k) {
        const Point2& p = (*pts)[k];
        if (!polygon::contains(outline, p) &&
            !(polygon::distance_to_boundary(outline, p) <= kMidlineTolerance)) {
          add(index(path, k), "point " + point_text(p) + " lies outside the outline (by " +
                                  num(polygon::distance_to_boundary(outline, p)) + " px)");
        }
      }
      const std::size_t ends[2] = {0, pts->size() - 1};
      for (int e = 0; e < 2; ++e) {
        const Point2& p = (*pts)[ends[e]];
        const double d = polygon::distance_to_boundary(outline, p);
        if (!(d <= kMidlineTolerance)) {
          add(index(path, ends[e]), std::string(e == 0 ? "first" : "last") + " point " +
                                        point_text(p) + " must lie on the outline (within 2 px)" +
                                        "; it is " + num(d) + " px away");
        }
      }
    }
    s.part.midline = std::move(*pts);
  }

  // ---- relations between parts ----

  // The index of the earlier part a reference names, or -1 (with a problem) when it names
  // none, this part itself or a later part.
  int resolve(const std::vector<PartState>& states, std::size_t i, const std::string& field,
              const std::string& name) {
    const std::string path = child(index("parts", i), field);
    const int k = first_named(name);
    if (k < 0) {
      add(path, "no part is named " + quote(name));
      return -1;
    }
    if (static_cast<std::size_t>(k) == i) {
      add(path, std::string("a part cannot ") +
                    (field == "attach_to" ? "attach to itself" : "be its own twin"));
      return -1;
    }
    if (static_cast<std::size_t>(k) > i) {
      add(path, quote(name) + " is a later part (parts[" + std::to_string(k) +
                    "]); only an earlier part can be named" + cycle_note(states, i, k));
      return -1;
    }
    return k;
  }

  int first_named(const std::string& name) const {
    const auto it = first_index_.find(name);
    return it == first_index_.end() ? -1 : it->second;
  }

  // " (this closes a cycle: a -> b -> a)" when following references from part k leads back to
  // part i, "" otherwise.
  std::string cycle_note(const std::vector<PartState>& states, std::size_t i, std::size_t k) const {
    std::string chain = states[i].part.name + " -> " + states[k].part.name;
    std::size_t at = k;
    for (std::size_t step = 0; step < std::min(states.size(), kMaxParts); ++step) {
      const PartAnnotation& p = states[at].part;
      const std::optional<std::string>& ref = p.attach_to ? p.attach_to : p.mirror_of;
      if (!ref) return "";
      const int next = first_named(*ref);
      if (next < 0) return "";
      chain += " -> " + states[next].part.name;
      if (static_cast<std::size_t>(next) == i) return " (this closes a cycle: " + chain + ")";
      at = static_cast<std::size_t>(next);
    }
    return "";
  }

  void check_relations(std::vector<PartState>& states) {
    for (std::size_t i = 0; i < states.size(); ++i) {
      PartState& s = states[i];
      if (!s.name_ok) continue;
      const auto [it, fresh] = first_index_.emplace(s.part.name, static_cast<int>(i));
      if (!fresh) {
        add(child(index("parts", i), "name"), "duplicate name " + quote(s.part.name) +
                                                  " (also parts[" + std::to_string(it->second) +
                                                  "].name)");
      }
    }

    // parent_known[i]: parts[i].parent is settled (-1 only for the root).
    std::vector<bool> parent_known(states.size(), false);
    for (std::size_t i = 0; i < states.size(); ++i) {
      PartState& s = states[i];
      PartAnnotation& part = s.part;
      if (!s.is_object) continue;
      const std::string path = index("parts", i);

      int explicit_parent = -1;
      if (part.attach_to) explicit_parent = resolve(states, i, "attach_to", *part.attach_to);
      if (part.mirror_of) part.twin = resolve(states, i, "mirror_of", *part.mirror_of);

      if (i == 0) {
        // The root attaches to nothing; resolve() has already refused any name it gives.
        parent_known[i] = !s.attach_given && !s.mirror_given;
        continue;
      }
      if (s.mirror_given) {
        if (part.twin < 0) continue;
        const auto twin = static_cast<std::size_t>(part.twin);
        if (twin == 0) {
          add(child(path, "mirror_of"), quote(*part.mirror_of) +
                                            " is the root part, which attaches to nothing; "
                                            "twins must share a parent");
          continue;
        }
        if (!parent_known[twin]) continue;  // the twin's own problems are reported
        const int twin_parent = states[twin].part.parent;
        if (s.attach_given) {
          if (explicit_parent < 0) continue;
          if (explicit_parent != twin_parent) {
            add(child(path, "mirror_of"),
                quote(*part.mirror_of) + " attaches to " +
                    quote(states[static_cast<std::size_t>(twin_parent)].part.name) +
                    " but this part attaches to " +
                    quote(states[static_cast<std::size_t>(explicit_parent)].part.name));
            continue;
          }
        }
        part.parent = twin_parent;
        parent_known[i] = true;
      } else if (s.attach_given) {
        if (explicit_parent < 0) continue;
        part.parent = explicit_parent;
        parent_known[i] = true;
      } else {
        // Default: the earlier part overlapping this one most. Only decidable when every outline
        // involved is sound; otherwise their own problems are reported.
        if (!s.outline_ok) continue;
        bool all_sound = true;
        for (std::size_t k = 0; k < i; ++k) all_sound = all_sound && states[k].outline_ok;
        if (!all_sound) continue;
        int best = -1;
        double best_area = kMinOverlapArea;
        for (std::size_t k = 0; k < i; ++k) {
          const double area = polygon::overlap_area(part.outline, states[k].part.outline);
          if (area > best_area) {
            best_area = area;
            best = static_cast<int>(k);
          }
        }
        if (best < 0) {
          add(path,
              "overlaps no earlier part and names none in attach_to; every part must "
              "join the creature");
          continue;
        }
        part.parent = best;
        parent_known[i] = true;
      }
    }
  }

  const AnnotationLoadOptions& options_;
  std::vector<Problem> problems_;
  std::size_t dropped_ = 0;
  std::unordered_map<std::string, int> first_index_;  // valid part name -> first part with it
  bool image_known_ = false;
  int image_width_ = 0;
  int image_height_ = 0;
};

}  // namespace

AnnotationLoadResult parse_annotations(std::string_view json_text,
                                       const AnnotationLoadOptions& options) {
  AnnotationLoadResult result;
  try {
    Validator validator(options);
    std::optional<Annotations> annotations = validator.run(json_text);
    if (!annotations) {
      // run() returns nothing only with a problem recorded; make sure of it.
      result.problems = validator.finish();
      if (result.problems.empty()) result.problems.push_back({"", "rejected"});
      return result;
    }
    result.problems = validator.finish();
    if (result.problems.empty()) result.annotations = std::move(annotations);
  } catch (const std::bad_alloc&) {
    result.annotations.reset();
    result.problems = {{"", "out of memory while reading the annotations"}};
  } catch (...) {
    result.annotations.reset();
    result.problems = {{"", "internal error while reading the annotations"}};
  }
  return result;
}

AnnotationLoadResult load_annotations(const std::filesystem::path& file,
                                      const AnnotationLoadOptions& options) {
  AnnotationLoadResult result;
  auto fail = [&result](std::string message) {
    result.problems = {{"", std::move(message)}};
    return result;
  };
  try {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) return fail("cannot read: is a directory");
    std::ifstream in(file, std::ios::binary);
    if (!in) return fail(std::string("cannot read: ") + std::strerror(errno));
    std::string text;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
      text.append(buffer, static_cast<std::size_t>(in.gcount()));
      if (text.size() > kMaxFileBytes) return fail("file is larger than 64 MiB");
    }
    if (in.bad()) return fail("cannot read: I/O error");
    return parse_annotations(text, options);
  } catch (const std::bad_alloc&) {
    return fail("out of memory while reading the file");
  } catch (...) {
    return fail("cannot read the file");
  }
}

std::string format_problem(const std::string& file, const Problem& problem) {
  std::string line = file + ": ";
  if (!problem.path.empty()) line += problem.path + ": ";
  line += problem.message;
  // One line, whatever the message holds.
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::replace(line.begin(), line.end(), '\r', ' ');
  return line;
}

namespace {

ordered_json point_json(const Point2& p) { return ordered_json::array({p.x(), p.y()}); }

ordered_json points_json(const std::vector<Point2>& pts) {
  ordered_json out = ordered_json::array();
  for (const Point2& p : pts) out.push_back(point_json(p));
  return out;
}

ordered_json part_json(const PartAnnotation& part) {
  ordered_json j = ordered_json::object();
  j["name"] = part.name;
  j["outline"] = points_json(part.outline);
  switch (part.symmetry.kind) {
    case SymmetryAnnotation::Kind::kAbsent:
      break;
    case SymmetryAnnotation::Kind::kAuto:
      j["symmetry"] = "auto";
      break;
    case SymmetryAnnotation::Kind::kExplicit:
      j["symmetry"] = {{"direction", point_json(part.symmetry.direction)},
                       {"angle_deg", part.symmetry.angle_deg}};
      break;
  }
  if (!part.landmarks.empty()) {
    ordered_json pairs = ordered_json::array();
    for (const LandmarkPair& pair : part.landmarks)
      pairs.push_back(ordered_json::array({point_json(pair.first), point_json(pair.second)}));
    j["landmarks"] = std::move(pairs);
  }
  if (!part.midline.empty()) j["midline"] = points_json(part.midline);
  if (part.thickness != 1.0) j["thickness"] = part.thickness;
  if (part.depth_offset != 0.0) j["depth_offset"] = part.depth_offset;
  if (part.attach_to) j["attach_to"] = *part.attach_to;
  if (part.mirror_of) j["mirror_of"] = *part.mirror_of;
  return j;
}

std::string compact(const ordered_json& j) {
  return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

}  // namespace

std::string write_annotations(const Annotations& annotations) {
  // One part per line: compact enough for 4096-point outlines, readable in a diff.
  std::string out = "{\n";
  out += "  \"format\": " + compact(kFormat) + ",\n";
  out += "  \"version\": 1,\n";
  out += "  \"image\": {\"width\": " + std::to_string(annotations.width) +
         ", \"height\": " + std::to_string(annotations.height) + "},\n";
  out += "  \"parts\": [";
  for (std::size_t i = 0; i < annotations.parts.size(); ++i) {
    out += i == 0 ? "\n    " : ",\n    ";
    out += compact(part_json(annotations.parts[i]));
  }
  out += annotations.parts.empty() ? "]\n" : "\n  ]\n";
  out += "}\n";
  return out;
}

}  // namespace cs
