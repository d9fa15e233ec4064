// Suggested annotations for a rectified drawing: the character's whole outline as one part and,
// where found, its eye pair with "auto" symmetry (estimated from the pair by the modeller).
//
// In: the drawing (8-bit BGR). Out: Annotations (pipeline/io/annotations.h) that pass
// cs::parse_annotations for a drawing of this size, or found = false when no character is
// there. Every suggestion is only a starting point the child edits.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>

#include "pipeline/capture/suggest_eyes.h"
#include "pipeline/capture/suggest_outline.h"
#include "pipeline/io/annotations.h"

namespace cs::capture {

struct SuggestOptions {
  OutlineOptions outline;
  EyeOptions eyes;
  std::string part_name = "body";
};

struct Suggestion {
  std::optional<cs::Annotations> annotations;  // empty: no drawing found
  std::optional<EyePair> eyes;
  OutlineSuggestion outline;
};

Suggestion suggest_annotations(const cv::Mat& drawing_bgr8, const SuggestOptions& options = {});

}  // namespace cs::capture
