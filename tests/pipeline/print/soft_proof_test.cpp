// Soft proof through the printer's ICC profile (issue #15, item 5), on Debian's generic CMYK
// profile (Ghostscript's SWOP, package libgs-common): greys stay grey, in-gamut colours barely
// move, out-of-gamut colours move into the gamut without collapsing onto one value, the boost
// lifts dull textures, bad profiles are errors, and the reported Delta E matches an independent
// OpenCV recomputation. Colours are measured with OpenCV's sRGB -> CIELAB (D65), not with lcms.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/print/soft_proof.h"

using namespace cs;

namespace {

cv::Mat row_of(const std::vector<cv::Vec3b>& colours) {
  cv::Mat m(1, static_cast<int>(colours.size()), CV_8UC3);
  for (int i = 0; i < m.cols; ++i) m.at<cv::Vec3b>(0, i) = colours[static_cast<std::size_t>(i)];
  return m;
}

cv::Mat lab_of(const cv::Mat& bgr) {  // CV_32FC3: L in [0,100], a, b
  cv::Mat f, lab;
  bgr.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);
  return lab;
}

double delta_e(const cv::Vec3f& x, const cv::Vec3f& y) { return cv::norm(x - y); }
double chroma(const cv::Vec3f& lab) { return std::hypot(lab[1], lab[2]); }

SoftProofResult proof(const cv::Mat& bgr, double boost = 0.0) {
  SoftProofOptions options;
  options.colour_boost = boost;
  SoftProofResult r = soft_proof_texture(bgr, options);
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.texture.size(), bgr.size());
  EXPECT_EQ(r.texture.type(), CV_8UC3);
  return r;
}

// Per-texel dE between input and proof, both measured with OpenCV.
std::vector<double> moved(const cv::Mat& in, const cv::Mat& out) {
  const cv::Mat a = lab_of(in), b = lab_of(out);
  std::vector<double> d;
  for (int i = 0; i < a.cols; ++i)
    d.push_back(delta_e(a.at<cv::Vec3f>(0, i), b.at<cv::Vec3f>(0, i)));
  return d;
}

TEST(SoftProof, FindsDebiansGenericCmykProfile) {
  const auto path = default_cmyk_profile();
  ASSERT_FALSE(path.empty()) << "no generic CMYK profile: scripts/install-deps.sh installs "
                                "libgs-common";
  EXPECT_TRUE(std::filesystem::is_regular_file(path));
  const SoftProofResult r = proof(cv::Mat(4, 4, CV_8UC3, cv::Scalar(90, 120, 150)));
  EXPECT_NE(r.profile_name.find("CMYK"), std::string::npos) << r.profile_name;
}

TEST(SoftProof, NeutralGreysStayNeutralOrderedAndWhiteStaysWhite) {
  std::vector<cv::Vec3b> greys;
  for (int v = 0; v <= 255; v += 15) greys.push_back(cv::Vec3b::all(static_cast<uchar>(v)));
  const SoftProofResult r = proof(row_of(greys));
  const cv::Mat lab = lab_of(r.texture);
  for (int i = 0; i < lab.cols; ++i) {
    EXPECT_LT(chroma(lab.at<cv::Vec3f>(0, i)), 2.0) << "grey " << int(greys[i][0]);  // max ~1.0
    // Mapped, not clipped: the shadows below the printer's black (L* ~17) stay apart too.
    if (i > 0) {
      EXPECT_GT(lab.at<cv::Vec3f>(0, i)[0], lab.at<cv::Vec3f>(0, i - 1)[0] + 0.5);
    }
  }
  const cv::Vec3b white = r.texture.at<cv::Vec3b>(0, r.texture.cols - 1);
  for (int c = 0; c < 3; ++c) EXPECT_GE(white[c], 254);
  EXPECT_GT(lab.at<cv::Vec3f>(0, 0)[0], 10.0);  // sRGB black prints as the printer's black
  EXPECT_LT(lab.at<cv::Vec3f>(0, 0)[0], 25.0);
}

TEST(SoftProof, InGamutMidColoursMoveLittle) {
  const cv::Mat mid = row_of({{100, 120, 150},
                              {90, 140, 110},
                              {140, 110, 100},
                              {120, 100, 130},
                              {128, 128, 128},
                              {80, 150, 200},
                              {150, 160, 170}});
  const SoftProofResult r = proof(mid);
  double sum = 0;
  for (double d : moved(mid, r.texture)) {
    EXPECT_LT(d, 5.0);  // measured 1.6 .. 3.1 (perceptual rendering, black point compensation)
    sum += d;
  }
  EXPECT_LT(sum / mid.cols, 3.5);
}

TEST(SoftProof, OutOfGamutBlueAndGreenMoveIntoTheGamut) {
  const cv::Mat primaries = row_of({{255, 0, 0}, {0, 255, 0}});  // sRGB blue, green (BGR)
  const SoftProofResult r = proof(primaries);
  const std::vector<double> d = moved(primaries, r.texture);
  EXPECT_GT(d[0], 60.0);  // measured 90.6
  EXPECT_GT(d[1], 40.0);  // measured 57.4
  const cv::Mat in = lab_of(primaries), out = lab_of(r.texture);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(chroma(out.at<cv::Vec3f>(0, i)), chroma(in.at<cv::Vec3f>(0, i)) - 40.0);
    EXPECT_GT(chroma(out.at<cv::Vec3f>(0, i)), 35.0);  // still a strong blue / green
  }
}

// Grey to full sRGB green and to full sRGB blue in 9 steps: the steps past the gamut boundary
// keep distinct colours (no run of them collapses onto the boundary colour), and the green one
// stays ordered in L*.
TEST(SoftProof, SaturationRampsAreMappedNotClipped) {
  std::vector<cv::Vec3b> green, blue;
  for (int s = 0; s <= 8; ++s) {
    const auto lo = static_cast<uchar>(128 - s * 16);
    const auto hi = static_cast<uchar>(std::min(255, 128 + s * 16));
    green.push_back({lo, hi, lo});
    blue.push_back({hi, lo, lo});
  }
  for (const auto* ramp : {&green, &blue}) {
    const SoftProofResult r = proof(row_of(*ramp));
    const cv::Mat lab = lab_of(r.texture);
    for (int i = 1; i < lab.cols; ++i) {
      EXPECT_GT(delta_e(lab.at<cv::Vec3f>(0, i), lab.at<cv::Vec3f>(0, i - 1)), 0.5)
          << (ramp == &green ? "green" : "blue") << " step " << i;  // measured >= 1.0
    }
    // The saturated end is moved far, and is not the same colour as the boundary step.
    EXPECT_GT(moved(row_of(*ramp), r.texture).back(), 40.0);
  }
  const cv::Mat lab = lab_of(proof(row_of(green)).texture);
  for (int i = 1; i < lab.cols; ++i) {
    EXPECT_GT(lab.at<cv::Vec3f>(0, i)[0], lab.at<cv::Vec3f>(0, i - 1)[0]) << "step " << i;
  }
}

TEST(SoftProof, BoostLiftsLightnessAndChromaOfADullTexture) {
  cv::Mat dull(64, 64, CV_8UC3);
  cv::RNG rng(15);
  for (int y = 0; y < dull.rows; ++y) {
    for (int x = 0; x < dull.cols; ++x) {
      const int base = rng.uniform(40, 110);
      dull.at<cv::Vec3b>(y, x) = {static_cast<uchar>(base + rng.uniform(-15, 16)),
                                  static_cast<uchar>(base + rng.uniform(-15, 16)),
                                  static_cast<uchar>(base + rng.uniform(-15, 16))};
    }
  }
  auto mean_l_and_chroma = [](const cv::Mat& bgr) {
    const cv::Mat lab = lab_of(bgr);
    double l = 0, c = 0;
    for (auto it = lab.begin<cv::Vec3f>(); it != lab.end<cv::Vec3f>(); ++it) {
      l += (*it)[0];
      c += chroma(*it);
    }
    return std::pair(l / lab.total(), c / lab.total());
  };
  const auto [l0, c0] = mean_l_and_chroma(proof(dull, 0.0).texture);
  const auto [l1, c1] = mean_l_and_chroma(proof(dull, 0.25).texture);
  const auto [l2, c2] = mean_l_and_chroma(proof(dull, 0.5).texture);
  EXPECT_GT(l1, l0 + 4.0);
  EXPECT_GT(l2, l1 + 3.0);
  EXPECT_GT(c1, c0 * 1.15);
  EXPECT_GT(c2, c1 * 1.1);
  // Paper white stays white, black stays the printer's black, greys stay grey.
  const cv::Mat ends = row_of({cv::Vec3b::all(0), cv::Vec3b::all(100), cv::Vec3b::all(255)});
  const cv::Mat plain = lab_of(proof(ends, 0.0).texture),
                boosted = lab_of(proof(ends, 1.0).texture);
  EXPECT_NEAR(boosted.at<cv::Vec3f>(0, 0)[0], plain.at<cv::Vec3f>(0, 0)[0], 1.0);
  EXPECT_NEAR(boosted.at<cv::Vec3f>(0, 2)[0], 100.0, 0.5);
  EXPECT_GT(boosted.at<cv::Vec3f>(0, 1)[0], plain.at<cv::Vec3f>(0, 1)[0] + 10.0);
  for (int i = 0; i < 3; ++i) EXPECT_LT(chroma(boosted.at<cv::Vec3f>(0, i)), 2.0);
}

TEST(SoftProof, BadInputsAreErrorsNotCrashes) {
  const cv::Mat texture(8, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  SoftProofOptions missing;
  missing.icc_profile = "/nonexistent/printer.icc";
  SoftProofResult r = soft_proof_texture(texture, missing);
  EXPECT_NE(r.error.find("not found"), std::string::npos) << r.error;
  EXPECT_TRUE(r.texture.empty());

  const auto garbage = std::filesystem::path(::testing::TempDir()) / "soft_proof_garbage.icc";
  std::ofstream(garbage) << "this is not an ICC profile, just some text long enough to read";
  SoftProofOptions bad;
  bad.icc_profile = garbage;
  r = soft_proof_texture(texture, bad);
  EXPECT_FALSE(r.error.empty());
  EXPECT_TRUE(r.texture.empty());
  std::filesystem::remove(garbage);

  EXPECT_FALSE(soft_proof_texture(cv::Mat(), {}).error.empty());
  EXPECT_FALSE(soft_proof_texture(cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)), {}).error.empty());
}

TEST(SoftProof, AnRgbPrinterProfileEqualToSrgbChangesAlmostNothing) {
  SoftProofOptions options;
  options.icc_profile = default_cmyk_profile().parent_path() / "default_rgb.icc";  // sRGB
  cv::Mat texture(32, 32, CV_8UC3);
  cv::randu(texture, 0, 256);
  const SoftProofResult r = soft_proof_texture(texture, options);
  ASSERT_EQ(r.error, "");
  EXPECT_LT(r.mean_dE_to_gamut, 1.0);
  EXPECT_LE(cv::norm(texture, r.texture, cv::NORM_INF), 4.0);
}

// mean_dE_to_gamut (lcms, Lab D50) against OpenCV's Lab (D65) of input and output, on a
// gradient with in- and out-of-gamut colours, read through a non-continuous ROI.
TEST(SoftProof, MeanDeltaEMatchesAnIndependentRecomputation) {
  cv::Mat big(80, 96, CV_8UC3);
  for (int y = 0; y < big.rows; ++y) {
    for (int x = 0; x < big.cols; ++x) {
      big.at<cv::Vec3b>(y, x) = {static_cast<uchar>(x * 255 / (big.cols - 1)),
                                 static_cast<uchar>(y * 255 / (big.rows - 1)),
                                 static_cast<uchar>((x * 7 + y * 3) % 256)};
    }
  }
  const cv::Mat roi = big(cv::Rect(8, 4, 80, 72));
  ASSERT_FALSE(roi.isContinuous());
  const SoftProofResult r = proof(roi);
  const cv::Mat a = lab_of(roi), b = lab_of(r.texture);
  double sum = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) sum += delta_e(a.at<cv::Vec3f>(y, x), b.at<cv::Vec3f>(y, x));
  }
  const double expected = sum / static_cast<double>(a.total());
  EXPECT_GT(expected, 5.0);  // the test texture really has out-of-gamut colours
  EXPECT_NEAR(r.mean_dE_to_gamut, expected, 0.05 * expected);  // D50 vs D65 Lab: ~2 %
}

}  // namespace
