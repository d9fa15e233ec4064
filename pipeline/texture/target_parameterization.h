// Target parameterisation (paper section 5.1): gives the ill-textured faces their own charts in the
// atlas, with a locally injective map and at least the texel density of the drawing around them.
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cs {

struct TargetParameterizationOptions {
  // Texels per drawing-frame unit length wanted in the charts; 0 takes the median density of the
  // source faces that touch the target region (the "drawing's texels around them").
  double texels_per_unit = 0.0;
  // Area-weighted share of chart faces that must reach the density (Tutte maps compress a few
  // faces near the chart boundary; 1.0 would size the chart for the worst sliver).
  double coverage_quantile = 0.95;
  int max_chart_faces = 6000;  // larger disc patches are split (Tutte distortion grows with size)
  int padding = 4;
  // ARAP iterations after Tutte (free boundary); a result with a flipped face is discarded.
  int arap_iterations = 10;  // texels between charts and around them (bilinear taps, gutters)
};

struct TargetChart {
  std::vector<int> faces;  // mesh faces in this chart
  cv::Rect rect;           // its texels in the atlas (row 0 at the top)
};

struct TargetParameterization {
  // The input with each flagged face's face_uv pointing at new uv rows inside its chart; the
  // texture is the input's, grown at the bottom when no free rectangle was given.
  TexturedMesh mesh;
  std::vector<TargetChart> charts;
  double texels_per_unit = 0.0;  // density the charts were laid out at
  std::vector<std::string> warnings;
};

// Splits the flagged faces (faces.size() == #F, nonzero = in the target) into topological discs,
// maps each by Tutte's embedding with mean-value weights onto a circle (bijective by Tutte's
// theorem, hence locally injective), relaxes it by free-boundary ARAP when that flips no face (so
// the density is even), and packs the charts into free_rect (atlas texels). An empty
// free_rect grows the atlas at the bottom instead (other uvs are remapped to keep their texels).
// When the charts do not fit, the density is lowered and a warning says so.
TargetParameterization parameterize_target(const TexturedMesh& input,
                                           const std::vector<std::uint8_t>& faces,
                                           const cv::Rect& free_rect,
                                           const TargetParameterizationOptions& options = {});


}  // namespace cs
