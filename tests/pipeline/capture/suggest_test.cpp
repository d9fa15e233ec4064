// Suggestions: the outline against the true character mask (IoU), the eye pair on a generated
// face, and that what is written passes the annotation loader.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "pipeline/capture/capture.h"
#include "pipeline/capture/photo_io.h"
#include "pipeline/capture/suggest_annotations.h"
#include "pipeline/io/annotations.h"
#include "tests/pipeline/capture/synthetic_photo.h"

namespace cs::capture {
namespace {

double iou(const std::vector<cs::Point2>& outline, const cv::Mat& truth) {
  // Rasterise at 1/16 px precision; annotation coordinates put pixel centres at +0.5.
  std::vector<cv::Point> pts;
  for (const auto& p : outline)
    pts.emplace_back(cvRound((p.x() - 0.5) * 16), cvRound((p.y() - 0.5) * 16));
  cv::Mat mask = cv::Mat::zeros(truth.size(), CV_8U);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_8, 4);
  const cv::Mat t = truth > 127;
  const double inter = cv::countNonZero(mask & t), uni = cv::countNonZero(mask | t);
  return uni > 0 ? inter / uni : 0;
}

void expect_loads(const cs::Annotations& a, cv::Size size) {
  const std::string text = cs::write_annotations(a);
  cs::AnnotationLoadOptions opt;
  opt.drawing_size = Eigen::Vector2i(size.width, size.height);
  const auto loaded = cs::parse_annotations(text, opt);
  for (const auto& p : loaded.problems) ADD_FAILURE() << cs::format_problem("suggested", p);
  EXPECT_TRUE(loaded.ok());
}

TEST(Suggest, OutlineAndEyesOfAGeneratedFace) {
  const auto d = testing::make_test_drawing(PaperSize::kA4, true);
  const Suggestion s = suggest_annotations(d.sheet);
  ASSERT_TRUE(s.annotations.has_value());
  const auto& part = s.annotations->parts.at(0);
  const double overlap = iou(part.outline, d.character_mask);
  ASSERT_TRUE(s.eyes.has_value());
  const double e1 = cv::norm(s.eyes->first - d.eyes[0]), e2 = cv::norm(s.eyes->second - d.eyes[1]);
  std::printf("[suggest] generated face: outline %zu points, IoU %.4f, eye errors %.2f %.2f px\n",
              part.outline.size(), overlap, e1, e2);
  EXPECT_GE(overlap, 0.97);
  EXPECT_LE(part.outline.size(), 4096u);
  EXPECT_LT(e1, 2.0);
  EXPECT_LT(e2, 2.0);
  ASSERT_EQ(part.landmarks.size(), 1u);
  EXPECT_EQ(part.symmetry.kind, cs::SymmetryAnnotation::Kind::kAuto);
  expect_loads(*s.annotations, d.sheet.size());
}

TEST(Suggest, ThroughCaptureOfATiltedPhoto) {
  const auto d = testing::make_test_drawing(PaperSize::kA4, true);
  testing::PhotoSpec spec;
  spec.rotation_deg = 20;
  spec.tilt_x_deg = 18;
  spec.sheet_fraction = 0.65;
  spec.shadow = 0.4;
  spec.noise_sigma = 2.0;
  const auto photo = testing::make_photo(d.sheet, spec);
  const CaptureResult r = capture_drawing(photo.photo);
  ASSERT_TRUE(r.ok()) << refusal_name(r.refusal) << " " << r.detail;
  const Suggestion s = suggest_annotations(r.drawing);
  ASSERT_TRUE(s.annotations.has_value());
  const double overlap = iou(s.annotations->parts[0].outline, d.character_mask);
  ASSERT_TRUE(s.eyes.has_value());
  const double e1 = cv::norm(s.eyes->first - d.eyes[0]), e2 = cv::norm(s.eyes->second - d.eyes[1]);
  std::printf("[suggest] captured photo: IoU %.4f, eye errors %.2f %.2f px\n", overlap, e1, e2);
  EXPECT_GE(overlap, 0.95);
  EXPECT_LT(e1, 3.0);
  EXPECT_LT(e2, 3.0);
  expect_loads(*s.annotations, r.drawing.size());
}

// A real child's drawing (AnimatedDrawings char1, MIT), photographed on grey paper.
TEST(Suggest, OutlineOfARealDrawing) {
  const auto img = read_image(std::string(CS_SOURCE_DIR) + "/tests/data/capture/char1_texture.png");
  ASSERT_TRUE(img.has_value()) << img.error().message;
  const auto mask = read_image(std::string(CS_SOURCE_DIR) + "/tests/data/capture/char1_mask.png");
  ASSERT_TRUE(mask.has_value()) << mask.error().message;
  cv::Mat truth;
  cv::cvtColor(*mask, truth, cv::COLOR_BGR2GRAY);
  const Suggestion s = suggest_annotations(*img);
  ASSERT_TRUE(s.annotations.has_value());
  const double overlap = iou(s.annotations->parts[0].outline, truth);
  std::printf("[suggest] char1: outline %zu points, IoU %.4f, eyes %s\n",
              s.annotations->parts[0].outline.size(), overlap, s.eyes ? "found" : "not found");
  EXPECT_GE(overlap, 0.90);
  expect_loads(*s.annotations, img->size());
}

TEST(Suggest, BlankSheetHasNoSuggestion) {
  const auto d = testing::make_test_drawing(PaperSize::kA4, true, false);
  EXPECT_FALSE(suggest_annotations(d.sheet).annotations.has_value());
  EXPECT_FALSE(suggest_annotations(cv::Mat()).annotations.has_value());
}

TEST(Suggest, WigglyOutlineStaysValidAndBounded) {
  // A blob with a fractal-ish boundary of thousands of wiggles.
  cv::Mat img(1200, 1600, CV_8UC3, cv::Scalar::all(255));
  std::vector<cv::Point> pts;
  const int n = 6000;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    const double r = 420 + 25 * std::sin(97 * t) + 12 * std::sin(611 * t) + 6 * std::sin(1423 * t);
    pts.emplace_back(cvRound(800 + r * std::cos(t)), cvRound(600 + r * std::sin(t)));
  }
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(200, 60, 30));
  const Suggestion s = suggest_annotations(img);
  ASSERT_TRUE(s.annotations.has_value());
  EXPECT_LE(s.annotations->parts[0].outline.size(), 4096u);
  EXPECT_GE(s.annotations->parts[0].outline.size(), 100u);
  expect_loads(*s.annotations, img.size());
  // A drawing that touches the image border still gives an outline inside the image.
  cv::Mat edge(300, 400, CV_8UC3, cv::Scalar::all(255));
  cv::rectangle(edge, cv::Rect(0, 50, 250, 200), cv::Scalar(30, 30, 200), cv::FILLED);
  const Suggestion e = suggest_annotations(edge);
  ASSERT_TRUE(e.annotations.has_value());
  expect_loads(*e.annotations, edge.size());
}

}  // namespace
}  // namespace cs::capture
