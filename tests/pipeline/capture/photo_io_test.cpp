#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/capture/photo_io.h"

namespace cs::capture {
namespace {

std::string png_bytes(const cv::Mat& m) {
  std::vector<uchar> buf;
  cv::imencode(".png", m, buf);
  return std::string(buf.begin(), buf.end());
}

TEST(PhotoIo, ProbesPngAndJpegSizes) {
  const cv::Mat m(37, 53, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_EQ(probe_image_size(png_bytes(m)), cv::Size(53, 37));
  std::vector<uchar> jpg;
  cv::imencode(".jpg", m, jpg);
  EXPECT_EQ(probe_image_size(std::string(jpg.begin(), jpg.end())), cv::Size(53, 37));
  EXPECT_FALSE(probe_image_size("").has_value());
  EXPECT_FALSE(probe_image_size("not an image at all").has_value());
}

TEST(PhotoIo, RefusesBrokenAndHugeImagesWithoutDecoding) {
  EXPECT_FALSE(decode_image("").has_value());
  std::string png = png_bytes(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(9)));
  EXPECT_FALSE(decode_image(png.substr(0, png.size() / 2)).has_value());  // truncated
  // A header that claims 100000 x 100000 pixels is refused before any allocation.
  std::string huge = png;
  const unsigned char dims[8] = {0, 1, 0x86, 0xA0, 0, 1, 0x86, 0xA0};
  for (int i = 0; i < 8; ++i) huge[16 + i] = static_cast<char>(dims[i]);
  const auto r = decode_image(huge);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PipelineErrc::kFormat);
  EXPECT_NE(r.error().message.find("megapixels"), std::string::npos) << r.error().message;
  EXPECT_FALSE(decode_image(png_bytes(cv::Mat(8, 8, CV_8UC3))).has_value());  // too small
}

TEST(PhotoIo, CompositesTransparencyOverWhite) {
  cv::Mat rgba(32, 32, CV_8UC4, cv::Scalar(0, 0, 255, 0));
  rgba(cv::Rect(0, 0, 16, 32)).setTo(cv::Scalar(0, 0, 255, 255));
  const auto r = decode_image(png_bytes(rgba));
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ(r->type(), CV_8UC3);
  EXPECT_EQ(r->at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(r->at<cv::Vec3b>(5, 25), cv::Vec3b(255, 255, 255));
}

TEST(PhotoIo, AtomicWriteLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "cs_photo_io_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const cv::Mat m(20, 30, CV_8UC3, cv::Scalar(10, 20, 30));
  const auto written = write_png_atomic(dir / "out.png", m);
  ASSERT_TRUE(written) << written.error().message;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  const auto back = read_image(dir / "out.png");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(cv::norm(*back, m, cv::NORM_INF), 0.0);
  const auto refused = write_png_atomic(dir / "missing_dir" / "out.png", m);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, PipelineErrc::kIo);
  const auto missing = read_image(dir / "nope.png");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, PipelineErrc::kIo);
  std::ofstream(dir / "empty.png").close();
  EXPECT_FALSE(read_image(dir / "empty.png").has_value());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cs::capture
