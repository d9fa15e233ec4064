// Annotation file, version 1: writing (shared/contracts/annotations.md), one part per line.
#include "pipeline/io/annotations.h"

#include "pipeline/io/internal/annotations.h"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>

namespace cs {
namespace {

using ordered_json = nlohmann::ordered_json;

using annotations_detail::kFormat;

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
