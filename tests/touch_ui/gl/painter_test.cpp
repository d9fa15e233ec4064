// The painter and the text on the offscreen display: shapes land on the pixels they should, a
// layer is one draw call, images keep their orientation, text has the size it is asked for.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "touch_ui/gl/display.h"
#include "touch_ui/gl/icons.h"
#include "touch_ui/gl/painter.h"
#include "touch_ui/gl/text.h"

namespace cs::touch_ui {
namespace {

class PainterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto d = create_display("offscreen", {320, 200, 0});
    ASSERT_TRUE(d) << d.error().message;
    display_ = std::move(*d);
    auto p = Painter::create();
    ASSERT_TRUE(p) << p.error().message;
    painter_ = std::move(*p);
    ASSERT_TRUE(display_->begin_frame());
    painter_->begin_frame(320, 200);
    painter_->clear({0, 0, 0, 255});
  }
  cv::Mat finish() {
    painter_->flush();
    EXPECT_TRUE(display_->end_frame());
    auto f = display_->read_frame();
    EXPECT_TRUE(f) << f.error().message;
    return f ? *f : cv::Mat();
  }
  static cv::Vec4b at(const cv::Mat& m, int x, int y) { return m.at<cv::Vec4b>(y, x); }
  std::unique_ptr<Display> display_;
  std::unique_ptr<Painter> painter_;
};

TEST_F(PainterTest, RectCoversExactlyItsPixelsTopLeftOrigin) {
  painter_->rect({10, 20, 30, 40}, {255, 0, 0, 255});
  const cv::Mat f = finish();
  ASSERT_EQ(f.type(), CV_8UC4);
  EXPECT_EQ(at(f, 10, 20), cv::Vec4b(0, 0, 255, 255));  // BGRA: red
  EXPECT_EQ(at(f, 39, 59), cv::Vec4b(0, 0, 255, 255));
  EXPECT_EQ(at(f, 40, 59), cv::Vec4b(0, 0, 0, 255));
  EXPECT_EQ(at(f, 10, 60), cv::Vec4b(0, 0, 0, 255));
  EXPECT_EQ(at(f, 9, 20), cv::Vec4b(0, 0, 0, 255));
  cv::Mat red;
  cv::inRange(f, cv::Scalar(0, 0, 250, 0), cv::Scalar(5, 5, 255, 255), red);
  EXPECT_EQ(cv::countNonZero(red), 30 * 40);
}

TEST_F(PainterTest, CircleAreaAndRoundedRectCornersAndOneDrawPerLayer) {
  painter_->circle({100, 100}, 40, {0, 255, 0, 255});
  painter_->rounded_rect({200, 20, 100, 60}, 20, {0, 0, 255, 255});
  painter_->line({10, 180}, {300, 180}, 6, {255, 255, 255, 255});
  painter_->polyline({{150, 150}, {170, 130}, {190, 150}}, 4, {255, 255, 0, 255});
  const cv::Mat f = finish();
  EXPECT_EQ(painter_->draw_calls(), 1);
  cv::Mat green;
  cv::inRange(f, cv::Scalar(0, 250, 0, 0), cv::Scalar(5, 255, 5, 255), green);
  const double area = cv::countNonZero(green);
  EXPECT_NEAR(area, 3.14159 * 40 * 40, 0.02 * 3.14159 * 40 * 40);
  // The rounded rect's corner pixel is background, its middle is blue.
  EXPECT_EQ(at(f, 201, 21), cv::Vec4b(0, 0, 0, 255));
  EXPECT_EQ(at(f, 250, 50), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(at(f, 205, 50), cv::Vec4b(255, 0, 0, 255));
  // The line is 6 px thick.
  int thick = 0;
  for (int y = 170; y < 190; ++y) thick += at(f, 150, y)[0] == 255 ? 1 : 0;
  EXPECT_EQ(thick, 6);
}

TEST_F(PainterTest, ImageKeepsItsOrientationAndEachImageIsALayer) {
  cv::Mat img(2, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 255};  // top-left red
  img.at<cv::Vec3b>(0, 1) = {0, 255, 0};  // top-right green
  img.at<cv::Vec3b>(1, 0) = {255, 0, 0};  // bottom-left blue
  img.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  auto tex = render::upload_texture(img, {false, false, GL_CLAMP_TO_EDGE});
  ASSERT_TRUE(tex) << tex.error().message;
  auto tex2 = render::upload_texture(img, {false, false, GL_CLAMP_TO_EDGE});
  ASSERT_TRUE(tex2);
  painter_->image(tex->get(), {0, 0, 100, 100});
  painter_->image(tex2->get(), {200, 0, 100, 100});
  const cv::Mat f = finish();
  EXPECT_EQ(painter_->draw_calls(), 2);
  EXPECT_EQ(at(f, 25, 25), cv::Vec4b(0, 0, 255, 255));
  EXPECT_EQ(at(f, 75, 25), cv::Vec4b(0, 255, 0, 255));
  EXPECT_EQ(at(f, 25, 75), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(at(f, 275, 75), cv::Vec4b(255, 255, 255, 255));
}

TEST_F(PainterTest, TextHasTheRequestedSizeAndCentres) {
  auto atlas = GlyphAtlas::create();
  ASSERT_TRUE(atlas) << atlas.error().message;
  const float width = (*atlas)->measure("HHHH", 40);
  EXPECT_GT(width, 4 * 20.0f);
  EXPECT_LT(width, 4 * 40.0f);
  (*atlas)->draw(*painter_, "HHHH", {160, 100}, 40, {255, 255, 255, 255}, HAlign::kCentre,
                 VAlign::kMiddle);
  const cv::Mat f = finish();
  cv::Mat ink;
  cv::extractChannel(f, ink, 0);
  const cv::Rect box = cv::boundingRect(ink > 128);
  // DejaVu Sans Bold's capital H is ~0.73 em tall; centred on (160, 100) within 2 px.
  EXPECT_NEAR(box.height, 0.73 * 40, 3);
  EXPECT_NEAR(box.x + box.width / 2.0, 160, 2.5);
  EXPECT_NEAR(box.y + box.height / 2.0, 100, 3);
  EXPECT_NEAR(box.width, width, 10);  // less the side bearings
}

TEST_F(PainterTest, EveryIconDrawsInsideItsSquare) {
  for (int i = 0; i < static_cast<int>(Icon::kNone); ++i) {
    painter_->begin_frame(320, 200);
    painter_->clear({0, 0, 0, 255});
    draw_icon(*painter_, static_cast<Icon>(i), {160, 100}, 80, {255, 255, 255, 255});
    const cv::Mat f = finish();
    ASSERT_TRUE(display_->begin_frame());
    cv::Mat ink;
    cv::extractChannel(f, ink, 1);
    const int pixels = cv::countNonZero(ink > 128);
    EXPECT_GT(pixels, 200) << "icon " << i;
    const cv::Rect box = cv::boundingRect(ink > 128);
    // Inside the square, give or take half a stroke.
    EXPECT_GE(box.x, 160 - 46) << "icon " << i;
    EXPECT_LE(box.x + box.width, 160 + 46) << "icon " << i;
    EXPECT_GE(box.y, 100 - 46) << "icon " << i;
    EXPECT_LE(box.y + box.height, 100 + 46) << "icon " << i;
  }
}

TEST(Utf8Test, DecodesAndReplacesMalformedBytes) {
  EXPECT_EQ(decode_utf8("A\xC3\xA9\xE2\x82\xAC"), (std::vector<char32_t>{'A', 0xE9, 0x20AC}));
  EXPECT_EQ(decode_utf8("\xF0\x9F\x90\xB7"), (std::vector<char32_t>{0x1F437}));
  EXPECT_EQ(decode_utf8("a\xFF"
                        "b"),
            (std::vector<char32_t>{'a', 0xFFFD, 'b'}));
  EXPECT_EQ(decode_utf8("\xE2\x82"), (std::vector<char32_t>{0xFFFD}));
  EXPECT_EQ(decode_utf8("\xC3(x"), (std::vector<char32_t>{0xFFFD, '(', 'x'}));
}

TEST(GlyphAtlasTest, MissingFontIsAClearError) {
  auto d = create_display("offscreen", {16, 16, 0});
  ASSERT_TRUE(d) << d.error().message;
  auto atlas = GlyphAtlas::create("/nonexistent/font.ttf");
  ASSERT_FALSE(atlas);
  EXPECT_NE(atlas.error().message.find("/nonexistent/font.ttf"), std::string::npos)
      << atlas.error().message;
}

}  // namespace
}  // namespace cs::touch_ui
