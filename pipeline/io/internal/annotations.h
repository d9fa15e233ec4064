// Internal to the annotation reader and writer (annotations*.cpp): the contract's limits, the
// message helpers and the validator, which records one Problem per broken rule.
#pragma once

#include "pipeline/io/annotations.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace cs::annotations_detail {

using json = nlohmann::json;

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
constexpr double kMaxAngleDeg = 90.0;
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

// Messages and JSON paths.
std::string num(double x);                // %.10g
std::string point_text(const Point2& p);  // "(u, v)"
// A user-supplied string for a one-line message: JSON-quoted (so control characters are
// escaped) and shortened.
std::string quote(const std::string& s);
std::string child(const std::string& path, const std::string& key);  // path.key or path["key"]
std::string index(const std::string& path, std::size_t i);           // path[i]
bool valid_name(const std::string& s);
const json* find_key(const json& object, const char* key);  // nullptr when absent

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

  // The annotations, or nullopt with at least one problem recorded.
  std::optional<Annotations> run(std::string_view text);
  std::vector<Problem> finish();  // the problems (at most kMaxProblems, then a count)
  void add(std::string path, std::string message);

 private:
  // ---- typed readers: each reports its own problem and returns nullopt on failure ----
  void type_problem(const std::string& path, const char* expected, const json& j);
  std::optional<double> number(const json& j, const std::string& path);
  std::optional<double> number_in(const json& j, const std::string& path, double lo, double hi);
  std::optional<std::int64_t> integer_in(const json& j, const std::string& path, std::int64_t lo,
                                         std::int64_t hi);
  const std::string* string(const json& j, const std::string& path);
  std::optional<Point2> point(const json& j, const std::string& path);
  std::optional<std::vector<Point2>> points(const json& j, const std::string& path);
  void check_keys(const json& object, const std::string& path,
                  std::initializer_list<const char*> known);

  // ---- the document (annotations.cpp) ----
  void check_format(const json& root);
  void check_version(const json& root);
  void check_image(const json& root, Annotations& result);
  void check_parts(const json& root, Annotations& result);

  // ---- one part, on its own (annotations_parts.cpp) ----
  void check_part(const json& j, const std::string& path, PartState& s);
  void check_outline(const json& j, const std::string& path, PartState& s);
  void check_inside_image(const std::vector<Point2>& pts, const std::string& path);
  bool inside_image(const Point2& p) const;
  void check_symmetry(const json& j, const std::string& path, SymmetryAnnotation& out);
  void check_landmarks(const json& j, const std::string& path, PartState& s);
  void check_midline(const json& j, const std::string& path, PartState& s);

  // ---- relations between parts (annotations_parts.cpp) ----
  int resolve(const std::vector<PartState>& states, std::size_t i, const std::string& field,
              const std::string& name);
  int first_named(const std::string& name) const;
  std::string cycle_note(const std::vector<PartState>& states, std::size_t i, std::size_t k) const;
  void check_relations(std::vector<PartState>& states);

  const AnnotationLoadOptions& options_;
  std::vector<Problem> problems_;
  std::size_t dropped_ = 0;
  std::unordered_map<std::string, int> first_index_;  // valid part name -> first part with it
  bool image_known_ = false;
  int image_width_ = 0;
  int image_height_ = 0;
};

}  // namespace cs::annotations_detail
