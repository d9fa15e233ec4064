// Colour for the printer (issue #15, item 5): soft-proofs a texture through the printer's ICC
// output profile with LittleCMS 2, so that what is shown and exported is what the printer will
// reproduce.
//
// Chain (one lcms transform, precalculated for 8-bit input):
//   sRGB --[boost, optional abstract Lab profile]--> printer profile (as output, PERCEPTUAL
//   intent with black point compensation: out-of-gamut colours, shadows below the printer's
//   black included, are compressed into the gamut, not clipped) --> printer profile (as input,
//   RELATIVE COLORIMETRIC: paper white shows as sRGB white) --> sRGB.
// This is what cmsCreateProofingTransform(..., cmsFLAGS_SOFTPROOFING |
// cmsFLAGS_BLACKPOINTCOMPENSATION) builds, written out as a cmsCreateExtendedTransform so that
// the boost can sit in the chain before the gamut mapping.
//
// Colour boost (pre-compensation for dark, dull CMYK prints), in CIELAB D50 (the ICC PCS), with
// b = colour_boost in [0,1] (clamped) and C, h the chroma and hue of (a, b):
//   L' = 100 * (L / 100) ^ (1 / (1 + b))   lifts darks and mid-tones; L = 0 and L = 100 are fixed
//   C' = C * (1 + b),  h' = h               more chroma; neutrals (C = 0) stay neutral
// so paper white stays white, black stays black and greys stay grey. b = 0.25 lifts L 50 -> 57.4
// and L 20 -> 27.6. The boosted colour may leave sRGB; the perceptual intent maps it back.
//
// In:  bgr: CV_8UC3, BGR (OpenCV's order), sRGB, any size (a texture atlas up to 2048 x 2048).
// Out: texture: CV_8UC3 BGR sRGB, same size; profile_name: the profile's description tag, or its
//      file name; mean_dE_to_gamut: mean over all texels of the CIE76 Delta E, in CIELAB D50
//      (lcms's ICC PCS), between the (boosted) input colour and its proofed colour -- how far the
//      texture is moved into the printer's gamut. error: non-empty on a missing or unusable
//      profile, an empty or non-CV_8UC3 image; nothing else is filled then (returned, not thrown).
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace cs {

struct SoftProofOptions {
  std::filesystem::path icc_profile;  // printer output profile (CMYK or RGB); empty = default
  double colour_boost = 0.0;          // 0..1: saturation/lightness pre-compensation (see above)
};

struct SoftProofResult {
  cv::Mat texture;              // CV_8UC3 BGR, same size: what the printer will reproduce, in sRGB
  std::string profile_name;     // the profile's description tag, or file name
  double mean_dE_to_gamut = 0;  // mean CIE76 dE (Lab D50) between (boosted) input and proof
  std::string error;            // empty on success
};

// A generic CMYK profile shipped by a Debian 12 package, found at run time: Ghostscript's
// "Artifex CMYK SWOP Profile" (package libgs-common,
// /usr/share/color/icc/ghostscript/default_cmyk.icc; older layouts under
// /usr/share/ghostscript/*/iccprofiles/ are searched too). Empty if none is installed.
std::filesystem::path default_cmyk_profile();

SoftProofResult soft_proof_texture(const cv::Mat& bgr, const SoftProofOptions& options);

}  // namespace cs
