#include "pipeline/capture/suggest_annotations.h"

#include "pipeline/core/polygon.h"

namespace cs::capture {

Suggestion suggest_annotations(const cv::Mat& bgr, const SuggestOptions& o) {
  Suggestion s;
  if (bgr.empty() || bgr.type() != CV_8UC3) return s;
  s.outline = suggest_outline(bgr, o.outline);
  if (!s.outline.found) return s;

  cs::PartAnnotation part;
  part.name = o.part_name;
  for (const auto& p : s.outline.outline) part.outline.emplace_back(p.x, p.y);

  s.eyes = suggest_eye_pair(bgr, s.outline.character_mask, s.outline.ink, o.eyes);
  if (s.eyes) {
    const cs::Point2 a(s.eyes->first.x, s.eyes->first.y), b(s.eyes->second.x, s.eyes->second.y);
    // The loader wants both points strictly inside the simplified outline.
    if ((a - b).norm() > 0 && cs::polygon::contains(part.outline, a) &&
        cs::polygon::contains(part.outline, b) &&
        cs::polygon::distance_to_boundary(part.outline, a) > 0.5 &&
        cs::polygon::distance_to_boundary(part.outline, b) > 0.5) {
      part.landmarks.push_back({a, b});
      part.symmetry.kind = cs::SymmetryAnnotation::Kind::kAuto;
    } else {
      s.eyes.reset();
    }
  }
  cs::Annotations ann;
  ann.width = bgr.cols;
  ann.height = bgr.rows;
  ann.parts.push_back(std::move(part));
  s.annotations = std::move(ann);
  return s;
}

}  // namespace cs::capture
