#include <gtest/gtest.h>

#include "pipeline/capture/colour.h"

namespace cs::capture {
namespace {

// Pairs and expected values from Sharma, Wu and Dalal (2005), table 1.
TEST(Colour, Ciede2000MatchesPublishedPairs) {
  struct Pair {
    cv::Vec3d a, b;
    double de;
  };
  const Pair pairs[] = {
      {{50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}, 2.0425},
      {{50.0, 3.1571, -77.2803}, {50.0, 0.0, -82.7485}, 2.8615},
      {{50.0, 0.0, 0.0}, {50.0, -1.0, 2.0}, 2.3669},
      {{50.0, 2.49, -0.001}, {50.0, -2.49, 0.0009}, 7.1792},
      {{50.0, 2.5, 0.0}, {73.0, 25.0, -18.0}, 27.1492},
      {{50.0, 2.5, 0.0}, {61.0, -5.0, 29.0}, 22.8977},
      {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
      {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
      {{90.9257, -0.5406, -0.9208}, {88.6381, -0.8985, -0.7239}, 1.5381},
      {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
  };
  for (const auto& p : pairs) {
    EXPECT_NEAR(delta_e_2000(p.a, p.b), p.de, 1e-4);
    EXPECT_NEAR(delta_e_2000(p.b, p.a), p.de, 1e-4);
  }
}

TEST(Colour, LabOfPrimaries) {
  const cv::Vec3d white = lab_from_srgb8({255, 255, 255});
  EXPECT_NEAR(white[0], 100.0, 0.01);
  EXPECT_NEAR(white[1], 0.0, 0.01);
  EXPECT_NEAR(white[2], 0.0, 0.01);
  const cv::Vec3d red = lab_from_srgb8({0, 0, 255});  // BGR
  EXPECT_NEAR(red[0], 53.24, 0.05);
  EXPECT_NEAR(red[1], 80.09, 0.1);
  EXPECT_NEAR(red[2], 67.20, 0.1);
}

TEST(Colour, LinearRoundTripIsExactOn8Bit) {
  cv::Mat all(1, 256, CV_8UC3);
  for (int i = 0; i < 256; ++i) all.at<cv::Vec3b>(0, i) = cv::Vec3b(i, 255 - i, i / 2);
  const cv::Mat back = linear_to_srgb8(srgb8_to_linear(all));
  EXPECT_EQ(cv::norm(all, back, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace cs::capture
