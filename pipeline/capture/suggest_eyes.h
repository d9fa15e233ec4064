// Suggested eye pair: two similar round blobs inside the character.
//
// In: the drawing (8-bit BGR) and its character mask (suggest_outline.h). Out: the best pair of
// blob centres in annotation image coordinates, first the left one in the image, or nothing.
// Candidates are dark dots (pupils, inked eyes) and paper-coloured round holes (eye whites);
// a pair is two candidates of one kind, of similar size and roundness, side by side (within 35
// degrees of horizontal), a few eye sizes apart.
#pragma once

#include <opencv2/core.hpp>

#include <optional>

namespace cs::capture {

struct EyeOptions {
  double dark_lightness = 45.0;     // CIELAB L below which ink is a dark dot
  double min_area_fraction = 2e-4;  // of the character's area
  double max_area_fraction = 0.04;
  double min_solidity = 0.8;    // area / convex hull area
  double max_elongation = 3.0;  // long / short side of the fitted rectangle
  double max_area_ratio = 2.5;  // between the two eyes
  double max_tilt_deg = 35.0;
  double min_gap_radii = 2.5;     // centre distance, in mean eye radii
  double max_gap_fraction = 0.6;  // centre distance, of the character's width
};

struct EyePair {
  cv::Point2d first, second;  // annotation image coordinates
  double radius_px = 0;       // mean equivalent radius
  double score = 0;
};

std::optional<EyePair> suggest_eye_pair(const cv::Mat& drawing_bgr8, const cv::Mat& character_mask,
                                        const cv::Mat& ink_mask, const EyeOptions& options = {});

}  // namespace cs::capture
