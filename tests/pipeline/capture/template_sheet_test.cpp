#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>

#include <string>

#include "pipeline/capture/sheet_detection.h"
#include "pipeline/capture/template_sheet.h"

namespace cs::capture {
namespace {

TEST(TemplateSheet, SizesAt150Dpi) {
  EXPECT_EQ(sheet_pixels(PaperSize::kA4), cv::Size(1754, 1240));
  EXPECT_EQ(sheet_pixels(PaperSize::kLetter), cv::Size(1650, 1275));
  EXPECT_EQ(paper_of_size({1754, 1240}), PaperSize::kA4);
  EXPECT_EQ(paper_of_size({1650, 1275}), PaperSize::kLetter);
  EXPECT_FALSE(paper_of_size({1240, 1754}).has_value());
}

TEST(TemplateSheet, MarkersDecodeToTheirCorners) {
  for (PaperSize paper : {PaperSize::kA4, PaperSize::kLetter}) {
    const cv::Mat sheet = render_template_sheet(paper);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    auto params = cv::aruco::DetectorParameters::create();
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    cv::aruco::detectMarkers(sheet, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50),
                             corners, ids, params);
    ASSERT_EQ(ids.size(), 4u);
    for (size_t i = 0; i < ids.size(); ++i) {
      const auto role = marker_role(ids[i]);
      ASSERT_TRUE(role.has_value());
      EXPECT_EQ(role->first, paper);
      const auto expected = marker_corners(paper, role->second);
      for (int k = 0; k < 4; ++k) EXPECT_LT(cv::norm(corners[i][k] - expected[k]), 0.6);
    }
    // On the perfect sheet the homography is the identity.
    const SheetDetection det = detect_sheet(sheet);
    ASSERT_EQ(det.status, SheetStatus::kFound);
    EXPECT_EQ(det.paper, paper);
    EXPECT_EQ(det.markers_found, 4);
    const auto sc = sheet_corners(paper);
    for (int k = 0; k < 4; ++k) EXPECT_LT(cv::norm(det.corners[k] - sc[k]), 0.5);
  }
}

// docs/template/ holds what render_template_sheet() draws (cs_make_template regenerates it).
TEST(TemplateSheet, CommittedPngsMatchTheRenderer) {
  for (PaperSize paper : {PaperSize::kA4, PaperSize::kLetter}) {
    const std::string file = std::string(CS_SOURCE_DIR) + "/docs/template/template_" +
                             (paper == PaperSize::kA4 ? "a4" : "letter") + ".png";
    const cv::Mat committed = cv::imread(file, cv::IMREAD_COLOR);
    ASSERT_FALSE(committed.empty()) << file;
    EXPECT_EQ(cv::norm(committed, render_template_sheet(paper), cv::NORM_INF), 0.0) << file;
  }
}

}  // namespace
}  // namespace cs::capture
