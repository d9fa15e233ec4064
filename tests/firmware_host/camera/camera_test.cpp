// The camera interface: the registry, the state machine, the file backend in full, and the real
// backends failing cleanly where there is no camera (as on this build machine).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "firmware_host/camera/camera_source.h"

namespace cs::camera {
namespace {

namespace fs = std::filesystem;

class FrameFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cs_camera_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // Three 1280 x 960 frames, each one flat colour, and a damaged file between them.
    const cv::Scalar colours[] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
    for (int i = 0; i < 3; ++i)
      cv::imwrite((dir_ / ("frame_" + std::to_string(i) + (i == 1 ? ".jpg" : ".png"))).string(),
                  cv::Mat(960, 1280, CV_8UC3, colours[i]));
    std::ofstream(dir_ / "frame_0b_damaged.png") << "not a png";
    std::ofstream(dir_ / "notes.txt") << "ignored";
  }
  void TearDown() override { fs::remove_all(dir_); }

  CameraConfig config() const {
    CameraConfig c;
    c.device = dir_.string();
    c.viewfinder_fps = 200;
    return c;
  }
  fs::path dir_;
};

// Which of the three frames a colour is.
int frame_index(const cv::Mat& img) {
  const cv::Vec3b p = img.at<cv::Vec3b>(img.rows / 2, img.cols / 2);
  if (p[0] > 200 && p[1] < 50) return 0;
  if (p[1] > 200 && p[0] < 50) return 1;
  if (p[2] > 200 && p[1] < 50) return 2;
  return -1;
}

// The error code of a failed call; nullopt when the call succeeded.
template <class T>
std::optional<CameraErrc> code_of(const Expected<T>& result) {
  if (result) return std::nullopt;
  return result.error().code;
}

TEST(CameraRegistry, HasTheThreeBackendsAndTakesMore) {
  const auto names = camera_backends();
  for (const char* n : {"file", "v4l2", "libcamera"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const auto none = create_camera("nonesuch", {});
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().code, CameraErrc::kUnknownBackend);
  EXPECT_TRUE(register_camera_backend("test_fake", make_file_camera));
  EXPECT_FALSE(register_camera_backend("test_fake", make_file_camera));  // names are unique
  EXPECT_FALSE(register_camera_backend("", make_file_camera));
  const auto fake = create_camera("test_fake", {});
  ASSERT_TRUE(fake.has_value());
  EXPECT_NE(*fake, nullptr);
}

TEST_F(FrameFolder, ViewfinderPlaysDownscaledFramesInOrderAndLoops) {
  auto created = create_camera("file", config());
  ASSERT_TRUE(created.has_value());
  CameraSource& cam = **created;
  EXPECT_EQ(cam.backend(), "file");
  ASSERT_TRUE(cam.open().has_value());
  EXPECT_EQ(cam.state(), CameraState::kOpen);
  std::mutex m;
  std::condition_variable cv;
  std::vector<int> seen;
  std::vector<cv::Size> sizes;
  ASSERT_TRUE(cam.start_viewfinder([&](const Frame& f) {
                   std::lock_guard lock(m);
                   seen.push_back(frame_index(f.image));
                   sizes.push_back(f.image.size());
                   cv.notify_all();
                 })
                  .has_value());
  EXPECT_EQ(cam.state(), CameraState::kStreaming);
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(20), [&] { return seen.size() >= 7; }));
  }
  EXPECT_TRUE(cam.stop_viewfinder().has_value());
  EXPECT_EQ(cam.state(), CameraState::kOpen);
  // The damaged file is skipped; the three good frames repeat in name order.
  for (size_t i = 0; i < 7; ++i) EXPECT_EQ(seen[i], static_cast<int>(i % 3)) << i;
  for (const auto& s : sizes) EXPECT_EQ(s, cv::Size(640, 480));
  cam.close();
  EXPECT_EQ(cam.state(), CameraState::kClosed);
}

TEST_F(FrameFolder, StillIsTheFullResolutionFrame) {
  auto cam = make_file_camera(config());
  ASSERT_TRUE(cam->open().has_value());
  const Expected<Frame> still = cam->capture_still();
  ASSERT_TRUE(still.has_value()) << still.error().message;
  EXPECT_EQ(still->image.size(), cv::Size(1280, 960));
  EXPECT_EQ(frame_index(still->image), 0);
  // While streaming too; the stream goes on afterwards.
  std::atomic<int> frames{0};
  ASSERT_TRUE(cam->start_viewfinder([&](const Frame&) { ++frames; }).has_value());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (frames < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const Expected<Frame> during = cam->capture_still();
  ASSERT_TRUE(during.has_value());
  EXPECT_EQ(during->image.size(), cv::Size(1280, 960));
  EXPECT_GE(frame_index(during->image), 0);
  EXPECT_EQ(cam->state(), CameraState::kStreaming);
  const int before = frames;
  while (frames < before + 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(frames, before + 3);
  cam->close();  // from streaming
  EXPECT_EQ(cam->state(), CameraState::kClosed);
}

TEST_F(FrameFolder, IllegalTransitionsAreRefused) {
  auto cam = make_file_camera(config());
  const auto cb = [](const Frame&) {};
  EXPECT_EQ(code_of(cam->capture_still()), CameraErrc::kBadState);
  EXPECT_EQ(code_of(cam->start_viewfinder(cb)), CameraErrc::kBadState);
  EXPECT_EQ(code_of(cam->stop_viewfinder()), CameraErrc::kBadState);
  ASSERT_TRUE(cam->open().has_value());
  EXPECT_EQ(code_of(cam->open()), CameraErrc::kBadState);
  EXPECT_EQ(code_of(cam->stop_viewfinder()), CameraErrc::kBadState);
  EXPECT_EQ(code_of(cam->start_viewfinder(nullptr)), CameraErrc::kBadState);
  ASSERT_TRUE(cam->start_viewfinder(cb).has_value());
  EXPECT_EQ(code_of(cam->start_viewfinder(cb)), CameraErrc::kBadState);
  cam->close();
  cam->close();                          // harmless
  ASSERT_TRUE(cam->open().has_value());  // and it opens again
}

TEST_F(FrameFolder, MissingOrEmptyFolderIsNoDevice) {
  CameraConfig c = config();
  c.device = (dir_ / "missing").string();
  auto cam = make_file_camera(c);
  const Expected<void> s = cam->open();
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, CameraErrc::kNoDevice);
  EXPECT_NE(s.error().message.find("missing"), std::string::npos);
  EXPECT_EQ(cam->state(), CameraState::kClosed);
  fs::create_directories(dir_ / "empty");
  c.device = (dir_ / "empty").string();
  EXPECT_EQ(code_of(make_file_camera(c)->open()), CameraErrc::kNoDevice);
  // A folder of damaged files opens, but its still is a decode error, not a crash.
  fs::create_directories(dir_ / "bad");
  std::ofstream(dir_ / "bad" / "x.jpg") << "garbage";
  c.device = (dir_ / "bad").string();
  auto bad = make_file_camera(c);
  ASSERT_TRUE(bad->open().has_value());
  EXPECT_EQ(code_of(bad->capture_still()), CameraErrc::kDecode);
}

TEST(V4l2Camera, FailsCleanlyWithoutADevice) {
  CameraConfig c;
  c.device = "/dev/video-no-such-device";
  auto cam = create_camera("v4l2", c);
  ASSERT_TRUE(cam.has_value());
  ASSERT_NE(*cam, nullptr);
  const Expected<void> s = (*cam)->open();
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, CameraErrc::kNoDevice);
  EXPECT_NE(s.error().message.find("/dev/video-no-such-device"), std::string::npos)
      << s.error().message;
  EXPECT_EQ((*cam)->state(), CameraState::kClosed);
  EXPECT_EQ(code_of((*cam)->capture_still()), CameraErrc::kBadState);
  // A file that is not a video device.
  c.device = "/dev/null";
  auto null_cam = make_v4l2_camera(c);
  const Expected<void> n = null_cam->open();
  ASSERT_FALSE(n.has_value());
  EXPECT_EQ(n.error().code, CameraErrc::kUnsupported) << n.error().message;
  EXPECT_NE(n.error().message.find("not a V4L2 device"), std::string::npos) << n.error().message;
  EXPECT_EQ(null_cam->state(), CameraState::kClosed);
}

TEST(LibcameraCamera, FailsCleanlyWithoutACamera) {
  ::setenv("LIBCAMERA_LOG_LEVELS", "*:FATAL", 1);
  auto cam = create_camera("libcamera", {});
  ASSERT_TRUE(cam.has_value());
  ASSERT_NE(*cam, nullptr);
  const Expected<void> s = (*cam)->open();
  ASSERT_FALSE(s.has_value()) << "a camera is attached: this test expects none";
  EXPECT_TRUE(s.error().code == CameraErrc::kNoDevice || s.error().code == CameraErrc::kOpenFailed)
      << errc_name(s.error().code);
  EXPECT_NE(s.error().message.find("libcamera"), std::string::npos) << s.error().message;
  EXPECT_EQ((*cam)->state(), CameraState::kClosed);
  EXPECT_EQ(code_of((*cam)->capture_still()), CameraErrc::kBadState);
  // Two sources share the process's one CameraManager and both fail the same way.
  auto second = make_libcamera_camera({});
  EXPECT_EQ(code_of(second->open()), s.error().code);
}

}  // namespace
}  // namespace cs::camera
