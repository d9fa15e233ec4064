// Annotation file, version 1: parsing and validation (shared/contracts/annotations.md). Here: the
// public functions, the parse, the typed readers and the document's own fields; the checks of
// the parts are in annotations_parts.cpp, writing in annotations_writer.cpp.
//
// The validator walks the JSON document once, records one Problem per broken rule (with the JSON
// path of the offending value) and only hands out Annotations when there is none. Nothing in
// here may throw out of the public functions or abort, whatever the bytes: every input comes
// from a file a child's session produced or a user edited.
#include "pipeline/io/annotations.h"

#include "pipeline/io/internal/annotations.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>
#include <system_error>

namespace cs {
namespace annotations_detail {

namespace {

bool plain_key(const std::string& k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

}  // namespace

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

std::string quote(const std::string& s) {
  constexpr std::size_t kMax = 40;
  const bool cut = s.size() > kMax;
  std::string q =
      json(cut ? s.substr(0, kMax) : s).dump(-1, ' ', true, json::error_handler_t::replace);
  return cut ? q + "..." : q;
}

std::string child(const std::string& path, const std::string& key) {
  if (!plain_key(key)) return path + "[" + quote(key) + "]";
  return path.empty() ? key : path + "." + key;
}

std::string index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

bool valid_name(const std::string& s) { return s.size() <= kMaxNameLength && plain_key(s); }

const json* find_key(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

namespace {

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

}  // namespace

std::optional<Annotations> Validator::run(std::string_view text) {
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

std::vector<Problem> Validator::finish() {
  if (dropped_ > 0)
    problems_.push_back({"", "and " + std::to_string(dropped_) + " more problems not listed"});
  return std::move(problems_);
}

void Validator::add(std::string path, std::string message) {
  if (problems_.size() < kMaxProblems) {
    problems_.push_back({std::move(path), std::move(message)});
  } else {
    ++dropped_;
  }
}

// ---- typed readers: each reports its own problem and returns nullopt on failure ----

void Validator::type_problem(const std::string& path, const char* expected, const json& j) {
  add(path, std::string("must be ") + expected + ", not " + j.type_name());
}

std::optional<double> Validator::number(const json& j, const std::string& path) {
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

std::optional<double> Validator::number_in(const json& j, const std::string& path, double lo,
                                           double hi) {
  const auto v = number(j, path);
  if (!v) return std::nullopt;
  if (*v < lo || *v > hi) {
    add(path, "must be " + num(lo) + " to " + num(hi) + ", not " + num(*v));
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> Validator::integer_in(const json& j, const std::string& path,
                                                  std::int64_t lo, std::int64_t hi) {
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

const std::string* Validator::string(const json& j, const std::string& path) {
  if (!j.is_string()) {
    type_problem(path, "a string", j);
    return nullptr;
  }
  return j.get_ptr<const std::string*>();
}

std::optional<Point2> Validator::point(const json& j, const std::string& path) {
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

std::optional<std::vector<Point2>> Validator::points(const json& j, const std::string& path) {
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

void Validator::check_keys(const json& object, const std::string& path,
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

void Validator::check_format(const json& root) {
  const json* format = find_key(root, "format");
  if (!format) {
    add("format", "missing (must be \"" + std::string(kFormat) + "\")");
    return;
  }
  const std::string* s = string(*format, "format");
  if (s && *s != kFormat)
    add("format", "must be \"" + std::string(kFormat) + "\", not " + quote(*s));
}

void Validator::check_version(const json& root) {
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

void Validator::check_image(const json& root, Annotations& result) {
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

void Validator::check_parts(const json& root, Annotations& result) {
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

}  // namespace annotations_detail

AnnotationLoadResult parse_annotations(std::string_view json_text,
                                       const AnnotationLoadOptions& options) {
  AnnotationLoadResult result;
  try {
    annotations_detail::Validator validator(options);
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
      if (text.size() > annotations_detail::kMaxFileBytes)
        return fail("file is larger than 64 MiB");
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

}  // namespace cs
