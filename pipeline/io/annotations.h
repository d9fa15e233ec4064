// Annotation file, version 1 (shared/contracts/annotations.md): parsing, validation, writing.
//
// In: the bytes of an annotation file and, optionally, the size of the drawing it is used with.
// Out: the parsed annotations in image coordinates (u right, v down, pixels), or one Problem per
// broken rule, each naming the JSON path. A file with any problem yields no annotations at all.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cs {

using Point2 = Eigen::Vector2d;  // [u, v] in image pixels

struct SymmetryAnnotation {
  enum class Kind { kAbsent, kExplicit, kAuto };
  Kind kind = Kind::kAbsent;
  Point2 direction = Point2(1, 0);  // P(n) in image coordinates, non-zero (kExplicit only)
  double angle_deg = 0.0;           // [0, 90] (kExplicit only)
};

struct LandmarkPair {
  Point2 first;
  Point2 second;
};

struct PartAnnotation {
  std::string name;
  std::vector<Point2> outline;  // simple closed polygon, first point not repeated
  SymmetryAnnotation symmetry;
  std::vector<LandmarkPair> landmarks;
  std::vector<Point2> midline;  // empty when absent
  double thickness = 1.0;
  double depth_offset = 0.0;
  std::optional<std::string> attach_to;  // as written in the file
  std::optional<std::string> mirror_of;  // as written in the file
  // Resolved by the loader: index of the part this one joins (-1 for the root) and of the
  // twin named by mirror_of (-1 if none).
  int parent = -1;
  int twin = -1;
};

struct Annotations {
  int width = 0;
  int height = 0;
  std::vector<PartAnnotation> parts;  // creation order; parts[0] is the root
};

struct Problem {
  std::string path;     // JSON path, e.g. "parts[2].outline" ("" for the document itself)
  std::string message;  // what is wrong, e.g. "polygon intersects itself between points 14 and 15"
};

struct AnnotationLoadOptions {
  // When set, image.width/height must equal this size (the drawing the file is used with).
  std::optional<Eigen::Vector2i> drawing_size;
};

struct AnnotationLoadResult {
  std::optional<Annotations> annotations;  // set only when problems is empty
  std::vector<Problem> problems;
  bool ok() const { return problems.empty() && annotations.has_value(); }
};

// Parses and validates every rule of the contract. Never throws, never aborts, on any input.
AnnotationLoadResult parse_annotations(std::string_view json_text,
                                       const AnnotationLoadOptions& options = {});

// Reads the file and calls parse_annotations; an unreadable file is one Problem with path "".
AnnotationLoadResult load_annotations(const std::filesystem::path& file,
                                      const AnnotationLoadOptions& options = {});

// "FILE: JSON-PATH: what" (or "FILE: what" when the path is empty), one line, no newline.
std::string format_problem(const std::string& file, const Problem& problem);

// Serialises to the contract format (explicit fields only; resolved indices are not written).
std::string write_annotations(const Annotations& annotations);

}  // namespace cs
