// Random valid annotation files (contract annotations.md) for the build's property test, its
// full-count script and the build fuzzer.
//
// Out: annotations in image coordinates that the loader accepts, and a drawing of the same size
// (each part filled with its own colour, its outline traced in black, CV_8UC3 BGR). The parts
// cover what a careless or inventive user draws: blobs with deep concavities, thin capsules,
// curled tails, pointed ears, sloppy jittered traces; planes from 0 to 90 degrees, "auto" with
// landmark pairs, inherited planes; midlines; random attach trees, mirror twins, parts that
// barely overlap their parent or (attached by name) do not reach it; thickness and depth_offset
// over the contract's whole range.
#pragma once

#include "pipeline/io/annotations.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>

namespace cs::testing {

// Where the generator's choices come from: a seeded engine, or a fuzzer's bytes.
class Choices {
 public:
  virtual ~Choices() = default;
  virtual double uniform(double lo, double hi) = 0;  // in [lo, hi]
  int integer(int lo, int hi);                       // in [lo, hi]
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
};

class SeededChoices final : public Choices {
 public:
  explicit SeededChoices(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) override;

 private:
  std::mt19937_64 engine_;
};

struct RandomAnnotationOptions {
  int min_parts = 1, max_parts = 7;
  int min_image = 256, max_image = 900;  // each side, pixels
  int attempts_per_part = 30;            // a part the loader refuses is drawn again
};

// Always a file the loader accepts: the root is redrawn until it is valid, and a later part that
// stays invalid after attempts_per_part draws is left out.
Annotations random_annotations(Choices& choices, const RandomAnnotationOptions& options = {});

cv::Mat random_drawing(const Annotations& annotations, Choices& choices);

}  // namespace cs::testing
