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

TEST(CameraRegistry, HasTheThreeBackendsAndTakesMore) {
  const auto names = camera_backends();
  for (const char* n : {"file", "v4l2", "libcamera"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const auto none = create_camera("nonesuch", {});
  EXPECT_EQ(none.source, nullptr);
  EXPECT_EQ(none.status.code, CameraErrc::kUnknownBackend);
  EXPECT_TRUE(register_camera_backend("test_fake", make_file_camera));
  EXPECT_FALSE(register_camera_backend("test_fake", make_file_camera));  // names are unique
  EXPECT_FALSE(register_camera_backend("", make_file_camera));
  EXPECT_NE(create_camera("test_fake", {}).source, nullptr);
}

TEST_F(FrameFolder, ViewfinderPlaysDownscaledFramesInOrderAndLoops) {
  auto created = create_camera("file", config());
  ASSERT_TRUE(created.status.ok());
  CameraSource& cam = *created.source;
  EXPECT_EQ(cam.backend(), "file");
  ASSERT_TRUE(cam.open().ok());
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
                  .ok());
  EXPECT_EQ(cam.state(), CameraState::kStreaming);
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(20), [&] { return seen.size() >= 7; }));
  }
  EXPECT_TRUE(cam.stop_viewfinder().ok());
  EXPECT_EQ(cam.state(), CameraState::kOpen);
  // The damaged file is skipped; the three good frames repeat in name order.
  for (size_t i = 0; i < 7; ++i) EXPECT_EQ(seen[i], static_cast<int>(i % 3)) << i;
  for (const auto& s : sizes) EXPECT_EQ(s, cv::Size(640, 480));
  cam.close();
  EXPECT_EQ(cam.state(), CameraState::kClosed);
}

TEST_F(FrameFolder, StillIsTheFullResolutionFrame) {
  auto cam = make_file_camera(config());
  ASSERT_TRUE(cam->open().ok());
  const StillResult still = cam->capture_still();
  ASSERT_TRUE(still.status.ok()) << still.status.message;
  EXPECT_EQ(still.frame.image.size(), cv::Size(1280, 960));
  EXPECT_EQ(frame_index(still.frame.image), 0);
  // While streaming too; the stream goes on afterwards.
  std::atomic<int> frames{0};
  ASSERT_TRUE(cam->start_viewfinder([&](const Frame&) { ++frames; }).ok());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (frames < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const StillResult during = cam->capture_still();
  ASSERT_TRUE(during.status.ok());
  EXPECT_EQ(during.frame.image.size(), cv::Size(1280, 960));
  EXPECT_GE(frame_index(during.frame.image), 0);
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
  EXPECT_EQ(cam->capture_still().status.code, CameraErrc::kBadState);
  EXPECT_EQ(cam->start_viewfinder(cb).code, CameraErrc::kBadState);
  EXPECT_EQ(cam->stop_viewfinder().code, CameraErrc::kBadState);
  ASSERT_TRUE(cam->open().ok());
  EXPECT_EQ(cam->open().code, CameraErrc::kBadState);
  EXPECT_EQ(cam->stop_viewfinder().code, CameraErrc::kBadState);
  EXPECT_EQ(cam->start_viewfinder(nullptr).code, CameraErrc::kBadState);
  ASSERT_TRUE(cam->start_viewfinder(cb).ok());
  EXPECT_EQ(cam->start_viewfinder(cb).code, CameraErrc::kBadState);
  cam->close();
  cam->close();                   // harmless
  ASSERT_TRUE(cam->open().ok());  // and it opens again
}

TEST_F(FrameFolder, MissingOrEmptyFolderIsNoDevice) {
  CameraConfig c = config();
  c.device = (dir_ / "missing").string();
  auto cam = make_file_camera(c);
  const Status s = cam->open();
  EXPECT_EQ(s.code, CameraErrc::kNoDevice);
  EXPECT_NE(s.message.find("missing"), std::string::npos);
  EXPECT_EQ(cam->state(), CameraState::kClosed);
  fs::create_directories(dir_ / "empty");
  c.device = (dir_ / "empty").string();
  EXPECT_EQ(make_file_camera(c)->open().code, CameraErrc::kNoDevice);
  // A folder of damaged files opens, but its still is a decode error, not a crash.
  fs::create_directories(dir_ / "bad");
  std::ofstream(dir_ / "bad" / "x.jpg") << "garbage";
  c.device = (dir_ / "bad").string();
  auto bad = make_file_camera(c);
  ASSERT_TRUE(bad->open().ok());
  EXPECT_EQ(bad->capture_still().status.code, CameraErrc::kDecode);
}

TEST(V4l2Camera, FailsCleanlyWithoutADevice) {
  CameraConfig c;
  c.device = "/dev/video-no-such-device";
  auto cam = create_camera("v4l2", c);
  ASSERT_NE(cam.source, nullptr);
  const Status s = cam.source->open();
  EXPECT_EQ(s.code, CameraErrc::kNoDevice);
  EXPECT_NE(s.message.find("/dev/video-no-such-device"), std::string::npos) << s.message;
  EXPECT_EQ(cam.source->state(), CameraState::kClosed);
  EXPECT_EQ(cam.source->capture_still().status.code, CameraErrc::kBadState);
  // A file that is not a video device.
  c.device = "/dev/null";
  auto null_cam = make_v4l2_camera(c);
  const Status n = null_cam->open();
  EXPECT_EQ(n.code, CameraErrc::kUnsupported) << n.message;
  EXPECT_NE(n.message.find("not a V4L2 device"), std::string::npos) << n.message;
  EXPECT_EQ(null_cam->state(), CameraState::kClosed);
}

TEST(LibcameraCamera, FailsCleanlyWithoutACamera) {
  ::setenv("LIBCAMERA_LOG_LEVELS", "*:FATAL", 1);
  auto cam = create_camera("libcamera", {});
  ASSERT_NE(cam.source, nullptr);
  const Status s = cam.source->open();
  ASSERT_FALSE(s.ok()) << "a camera is attached: this test expects none";
  EXPECT_TRUE(s.code == CameraErrc::kNoDevice || s.code == CameraErrc::kOpenFailed)
      << errc_name(s.code);
  EXPECT_NE(s.message.find("libcamera"), std::string::npos) << s.message;
  EXPECT_EQ(cam.source->state(), CameraState::kClosed);
  EXPECT_EQ(cam.source->capture_still().status.code, CameraErrc::kBadState);
  // Two sources share the process's one CameraManager and both fail the same way.
  auto second = make_libcamera_camera({});
  EXPECT_EQ(second->open().code, s.code);
}

}  // namespace
}  // namespace cs::camera
