// White balance and exposure normalisation against the unpainted paper.
//
// In: the rectified sheet (8-bit BGR sRGB) and, when the sheet was found by its markers, the
// paper size (its black markers then give the black level: flare and haze). Out: the sheet with
// the paper mapped to white (255, 255, 255) everywhere, shadows and colour casts removed, and
// the light level that was measured.
//
// In linear light, each channel c of a photo is modelled as I_c(x) = g_c(x) R_c(x) + f_c, with
// R the printed reflectance, g a smooth illumination (shadow, vignetting, colour of the light,
// exposure) and f the flare. log(I_c - f_c) over the paper is fitted by a bivariate polynomial,
// found as the upper envelope of the sheet (ink only ever darkens the paper), then
// R_c = (I_c - f_c) / g_c.
#pragma once

#include <opencv2/core.hpp>

#include <optional>

#include "pipeline/capture/template_sheet.h"

namespace cs::capture {

struct PaperNormalisationOptions {
  int degree = 3;       // of the illumination polynomial in (u, v)
  int work_size = 256;  // the fit runs on the sheet shrunk to this width
  int iterations = 10;
  double tolerance = 0.035;  // log units: pixels this much below the envelope are not paper
};

struct PaperNormalisation {
  cv::Mat image;                  // 8-bit BGR, paper white
  cv::Vec3d paper_linear{};       // median paper level per channel (linear, before correction)
  cv::Vec3d black_linear{};       // flare per channel (linear), 0 without markers
  double paper_fraction = 0;      // share of the sheet taken as unpainted paper
  double illumination_ratio = 1;  // darkest / brightest paper luminance on the sheet (shadows)
};

// template_paper: the paper whose markers are printed on this sheet (nullopt: no markers).
PaperNormalisation normalise_against_paper(const cv::Mat& rectified_bgr8,
                                           std::optional<PaperSize> template_paper,
                                           const PaperNormalisationOptions& options = {});

}  // namespace cs::capture
