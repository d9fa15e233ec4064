// Capture on synthetic photos with known ground truth: corner accuracy at the output
// resolution, colour fidelity (CIEDE2000) and every refusal.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

#include "pipeline/capture/capture.h"
#include "pipeline/capture/colour.h"
#include "tests/pipeline/capture/synthetic_photo.h"

namespace cs::capture {
namespace {

using testing::make_photo;
using testing::make_test_drawing;
using testing::PhotoSpec;
using testing::TestDrawing;

struct Metrics {
  double corner_error_px = 1e9;  // worst of the four, output pixels
  double paper_de = 1e9;         // CIEDE2000 of the mean paper colour vs white
  double paper_pixel_de_median = 1e9;
  double worst_patch_de = 1e9;  // CIEDE2000 of the mean patch colour vs the original
};

cv::Vec3d mean_lab(const cv::Mat& lab, const cv::Mat& mask) {
  const cv::Scalar m = cv::mean(lab, mask);
  return {m[0], m[1], m[2]};
}

Metrics evaluate(const TestDrawing& d, const testing::SyntheticPhoto& photo, const CaptureResult& r,
                 PaperSize paper) {
  Metrics m;
  const auto sc = sheet_corners(paper);
  m.corner_error_px = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d got = testing::apply(r.photo_to_sheet, photo.corners[i]);
    m.corner_error_px = std::max(m.corner_error_px, cv::norm(got - cv::Point2d(sc[i].x, sc[i].y)));
  }
  if (r.drawing.empty()) return m;
  const cv::Mat lab = lab_image(r.drawing);
  // Paper: white in the original, 14 px away from anything else and from the sheet edge.
  cv::Mat white;
  cv::inRange(d.sheet, cv::Scalar::all(255), cv::Scalar::all(255), white);
  cv::erode(white, white, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(29, 29)));
  white.rowRange(0, 30).setTo(0);
  white.rowRange(white.rows - 30, white.rows).setTo(0);
  white.colRange(0, 30).setTo(0);
  white.colRange(white.cols - 30, white.cols).setTo(0);
  m.paper_de = delta_e_2000(mean_lab(lab, white), cv::Vec3d(100, 0, 0));
  std::vector<double> per_pixel;
  for (int y = 0; y < lab.rows; y += 7)
    for (int x = 0; x < lab.cols; x += 7)
      if (white.at<uchar>(y, x)) {
        const cv::Vec3f p = lab.at<cv::Vec3f>(y, x);
        per_pixel.push_back(delta_e_2000(cv::Vec3d(p[0], p[1], p[2]), cv::Vec3d(100, 0, 0)));
      }
  std::nth_element(per_pixel.begin(), per_pixel.begin() + per_pixel.size() / 2, per_pixel.end());
  m.paper_pixel_de_median = per_pixel[per_pixel.size() / 2];
  m.worst_patch_de = 0;
  for (const auto& patch : d.patches) {
    cv::Mat mask = cv::Mat::zeros(lab.size(), CV_8U);
    const cv::Rect inner(patch.rect.x + 15, patch.rect.y + 15, patch.rect.width - 30,
                         patch.rect.height - 30);
    mask(inner).setTo(255);
    m.worst_patch_de =
        std::max(m.worst_patch_de, delta_e_2000(mean_lab(lab, mask), lab_from_srgb8(patch.bgr)));
  }
  return m;
}

void report(const char* name, const CaptureResult& r, const Metrics& m) {
  std::printf(
      "[capture] %-22s method=%s markers=%d corner_err=%.3f px paper_dE00=%.2f "
      "(pixel median %.2f) worst_patch_dE00=%.2f blur=%.2f px [%s]\n",
      name, r.method == SheetMethod::kMarkers ? "markers" : "outline", r.markers_found,
      m.corner_error_px, m.paper_de, m.paper_pixel_de_median, m.worst_patch_de, r.blur_sigma_px,
      r.detail.c_str());
}

// Accepted photos: corners within 2 px at 150 dpi; colours within the stated CIEDE2000.
struct AcceptCase {
  const char* name;
  PhotoSpec spec;
  PaperSize paper = PaperSize::kA4;
  bool markers = true;
  double max_corner_px = 2.0;
  double max_paper_de = 2.0;                         // mean paper colour vs white
  double max_patch_de = 4.0;                         // mean colour of each patch vs the original
  std::optional<SheetMethod> method = std::nullopt;  // default: markers when the sheet has them
};

class CaptureAccepts : public ::testing::TestWithParam<AcceptCase> {};

TEST_P(CaptureAccepts, CornersAndColours) {
  const AcceptCase& c = GetParam();
  const TestDrawing d = make_test_drawing(c.paper, c.markers);
  const auto photo = make_photo(d.sheet, c.spec);
  const CaptureResult r = capture_drawing(photo.photo);
  ASSERT_TRUE(r.ok()) << c.name << ": " << refusal_name(r.refusal) << " " << r.detail
                      << r.internal_error;
  EXPECT_EQ(r.paper, c.paper);
  EXPECT_EQ(r.drawing.size(), sheet_pixels(c.paper));
  EXPECT_EQ(r.method,
            c.method.value_or(c.markers ? SheetMethod::kMarkers : SheetMethod::kPaperOutline));
  const Metrics m = evaluate(d, photo, r, c.paper);
  report(c.name, r, m);
  std::printf("[capture] %-22s occluder reach %.0f px\n", c.name, r.occluder_reach_px);
  EXPECT_LT(m.corner_error_px, c.max_corner_px);
  EXPECT_LT(m.paper_de, c.max_paper_de);
  EXPECT_LT(m.worst_patch_de, c.max_patch_de);
}

PhotoSpec spec(std::initializer_list<std::function<void(PhotoSpec&)>> edits) {
  PhotoSpec s;
  for (const auto& e : edits) e(s);
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    Synthetic, CaptureAccepts,
    ::testing::Values(
        AcceptCase{"frontal", spec({})}, AcceptCase{"tilted_rotated", spec({[](PhotoSpec& s) {
                                                      s.rotation_deg = 25;
                                                      s.tilt_x_deg = 22;
                                                      s.tilt_y_deg = -12;
                                                      s.sheet_fraction = 0.62;
                                                    }})},
        AcceptCase{"upside_down", spec({[](PhotoSpec& s) {
                     s.rotation_deg = 178;
                     s.tilt_x_deg = 10;
                   }})},
        AcceptCase{"portrait_in_frame", spec({[](PhotoSpec& s) {
                     s.rotation_deg = 90;
                     s.sheet_fraction = 0.52;
                     s.photo_size = cv::Size(1600, 1200);
                   }})},
        AcceptCase{"shadow_warm_light", spec({[](PhotoSpec& s) {
                     s.shadow = 0.55;
                     s.light_bgr = cv::Vec3d(0.62, 0.85, 1.0);
                     s.vignetting = 0.25;
                   }}),
                   PaperSize::kA4, true, 2.0, 2.0, 5.0},
        AcceptCase{"faint_washed_out", spec({[](PhotoSpec& s) {
                     s.exposure = 0.22;
                     s.flare = 0.05;
                     s.noise_sigma = 1.5;
                   }}),
                   PaperSize::kA4, true, 2.0, 2.0, 5.0},
        AcceptCase{"blur_and_noise", spec({[](PhotoSpec& s) {
                     s.blur_sigma = 1.3;
                     s.noise_sigma = 3.0;
                     s.rotation_deg = -8;
                   }}),
                   PaperSize::kA4, true, 2.0, 2.0, 5.0},
        AcceptCase{"jpeg_shadow_noise", spec({[](PhotoSpec& s) {
                     s.jpeg_quality = 80;
                     s.shadow = 0.45;
                     s.noise_sigma = 2.5;
                     s.light_bgr = cv::Vec3d(1.0, 0.92, 0.8);
                     s.tilt_y_deg = 20;
                   }}),
                   PaperSize::kA4, true, 2.0, 2.0, 5.0},
        AcceptCase{"one_corner_covered", spec({[](PhotoSpec& s) {
                     s.covered_corner = 1;
                     s.rotation_deg = 6;
                   }})},
        AcceptCase{"two_corners_covered", spec({[](PhotoSpec& s) {
                     s.covered_corner = 0;
                     s.second_covered_corner = 1;
                     s.sheet_fraction = 0.7;
                   }}),
                   PaperSize::kA4, true, 2.0, 2.0, 4.0, SheetMethod::kPaperOutline},
        AcceptCase{"light_table_markers_only", spec({[](PhotoSpec& s) {
                     s.light_table = true;
                     s.rotation_deg = 15;
                     s.tilt_y_deg = 15;
                     s.sheet_fraction = 0.62;
                   }})},
        AcceptCase{"large_photo", spec({[](PhotoSpec& s) {
                     s.photo_size = cv::Size(2800, 2100);
                     s.sheet_fraction = 0.62;
                     s.rotation_deg = -20;
                     s.tilt_x_deg = 12;
                     s.blur_sigma = 1.0;
                   }})},
        AcceptCase{"letter", spec({[](PhotoSpec& s) { s.tilt_x_deg = 15; }}), PaperSize::kLetter},
        AcceptCase{"plain_paper_outline", spec({[](PhotoSpec& s) {
                     s.rotation_deg = 12;
                     s.tilt_x_deg = 15;
                   }}),
                   PaperSize::kA4, false},
        AcceptCase{"plain_letter_outline", spec({[](PhotoSpec& s) { s.rotation_deg = -5; }}),
                   PaperSize::kLetter, false},
        AcceptCase{"plain_tilted_sideways", spec({[](PhotoSpec& s) {
                     s.tilt_y_deg = 20;
                     s.noise_sigma = 6;
                   }}),
                   PaperSize::kA4, false},
        AcceptCase{"plain_letter_tilted", spec({[](PhotoSpec& s) {
                     s.tilt_x_deg = 32;
                     s.rotation_deg = 10;
                     s.sheet_fraction = 0.6;
                   }}),
                   PaperSize::kLetter, false},
        AcceptCase{"plain_corner_covered", spec({[](PhotoSpec& s) {
                     s.covered_corner = 2;
                     s.rotation_deg = 4;
                   }}),
                   PaperSize::kA4, false}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

// Refusals: each gets its own one-line instruction.
struct RefuseCase {
  const char* name;
  PhotoSpec spec;
  Refusal expected;
  bool markers = true;
  bool creature = true;
  bool sheet = true;  // false: the photo shows only the table
};

class CaptureRefuses : public ::testing::TestWithParam<RefuseCase> {};

TEST_P(CaptureRefuses, WithItsMessage) {
  const RefuseCase& c = GetParam();
  const TestDrawing d = make_test_drawing(PaperSize::kA4, c.markers, c.creature);
  cv::Mat photo;
  if (c.sheet) {
    photo = make_photo(d.sheet, c.spec).photo;
  } else {
    photo = testing::make_background(c.spec.photo_size, 3);
  }
  const CaptureResult r = capture_drawing(photo);
  std::printf("[capture] refuse %-16s -> %s: \"%s\" (%s)\n", c.name,
              std::string(refusal_name(r.refusal)).c_str(),
              std::string(refusal_message(r.refusal)).c_str(), r.detail.c_str());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.drawing.empty());
  EXPECT_EQ(r.refusal, c.expected) << refusal_name(r.refusal) << ": " << r.detail;
}

INSTANTIATE_TEST_SUITE_P(
    Synthetic, CaptureRefuses,
    ::testing::Values(RefuseCase{"no_sheet", PhotoSpec{}, Refusal::kNoSheet, true, true, false},
                      RefuseCase{"cut_off",
                                 spec({[](PhotoSpec& s) { s.offset = cv::Point2d(420, 0); }}),
                                 Refusal::kSheetCutOff},
                      RefuseCase{"cut_off_plain",
                                 spec({[](PhotoSpec& s) { s.offset = cv::Point2d(0, 330); }}),
                                 Refusal::kSheetCutOff, false},
                      RefuseCase{"corners_covered_light_table", spec({[](PhotoSpec& s) {
                                   s.covered_corner = 0;
                                   s.second_covered_corner = 1;
                                   s.light_table = true;
                                 }}),
                                 Refusal::kCornerCovered},
                      RefuseCase{"hand_on_drawing", spec({[](PhotoSpec& s) {
                                   s.covered_corner = 1;
                                   s.finger_scale = 3.5;
                                   s.sheet_fraction = 0.7;
                                 }}),
                                 Refusal::kHandOnDrawing},
                      RefuseCase{"too_dark", spec({[](PhotoSpec& s) {
                                   s.exposure = 0.012;
                                   s.noise_sigma = 1.5;
                                 }}),
                                 Refusal::kTooDark},
                      RefuseCase{"blurred", spec({[](PhotoSpec& s) { s.blur_sigma = 5.0; }}),
                                 Refusal::kTooBlurred},
                      RefuseCase{"blank", PhotoSpec{}, Refusal::kBlank, true, false},
                      RefuseCase{"blank_plain", PhotoSpec{}, Refusal::kBlank, false, false},
                      RefuseCase{"too_far", spec({[](PhotoSpec& s) { s.sheet_fraction = 0.28; }}),
                                 Refusal::kTooFar}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

TEST(Capture, EveryRefusalHasOneShortLine) {
  for (Refusal r :
       {Refusal::kUnreadable, Refusal::kTooDark, Refusal::kNoSheet, Refusal::kSheetCutOff,
        Refusal::kCornerCovered, Refusal::kTooFar, Refusal::kTooBlurred, Refusal::kBlank}) {
    const std::string_view m = refusal_message(r);
    EXPECT_FALSE(m.empty());
    EXPECT_LE(m.size(), 60u) << m;
    EXPECT_EQ(m.find('\n'), std::string_view::npos);
  }
  EXPECT_NE(refusal_message(Refusal::kBlank).find("No drawing found"), std::string_view::npos);
}

TEST(Capture, BadInputIsRefusedNotThrown) {
  EXPECT_EQ(capture_drawing(cv::Mat()).refusal, Refusal::kUnreadable);
  EXPECT_EQ(capture_drawing(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))).refusal,
            Refusal::kUnreadable);
  const CaptureResult tiny = capture_drawing(cv::Mat(20, 20, CV_8UC3, cv::Scalar::all(255)));
  EXPECT_FALSE(tiny.ok());
  const CaptureResult noise = [] {
    cv::Mat m(480, 640, CV_8UC3);
    cv::randu(m, 0, 255);
    return capture_drawing(m);
  }();
  EXPECT_FALSE(noise.ok());
}

}  // namespace
}  // namespace cs::capture

namespace cs::capture {
namespace {

// A drawing that runs off the paper's edge is not a hand: it stops at the edge in the photo.
TEST(Capture, DrawingToTheEdgeIsNotAHand) {
  auto d = testing::make_test_drawing(PaperSize::kA4, true);
  cv::rectangle(d.sheet, cv::Rect(0, 560, 900, 120), cv::Scalar(40, 160, 60), cv::FILLED);
  cv::rectangle(d.sheet, cv::Rect(700, 1000, 300, 240), cv::Scalar(150, 40, 40), cv::FILLED);
  testing::PhotoSpec spec;
  spec.rotation_deg = 7;
  const auto photo = testing::make_photo(d.sheet, spec);
  const CaptureResult r = capture_drawing(photo.photo);
  std::printf("[capture] drawing to the edge: occluder reach %.0f px\n", r.occluder_reach_px);
  EXPECT_TRUE(r.ok()) << refusal_name(r.refusal) << " " << r.detail;
  EXPECT_LT(r.occluder_reach_px, 1.0);
}

}  // namespace
}  // namespace cs::capture
