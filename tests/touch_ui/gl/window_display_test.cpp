// The "window" display (development): a clear failure without $DISPLAY, and, when Xvfb is
// installed, one frame of the attract screen drawn into a real X11 window on a private Xvfb and
// read back from the window surface, matching the offscreen render within the golden tolerance;
// button 1 press / motion / release sent to the window arrive as finger 0 on the "window" input,
// and WM_DELETE_WINDOW ends it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include <GLES3/gl3.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "touch_ui/gl/display.h"
#include "touch_ui/gl/screens.h"
#include "touch_ui/gl/touch_input.h"

#include <X11/Xlib.h>
#undef Status

namespace cs::touch_ui {
namespace {

constexpr int kW = 960, kH = 540;

// Sets or unsets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::optional<std::string> find_xvfb() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::filesystem::path candidate =
        std::filesystem::path(dirs.substr(start, end - start)) / "Xvfb";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return std::nullopt;
}

// Xvfb on the first free display number from :73, for the test's lifetime.
class PrivateXvfb {
 public:
  explicit PrivateXvfb(const std::string& binary) {
    for (int n = 73; n < 140; ++n) {
      const std::string socket = "/tmp/.X11-unix/X" + std::to_string(n);
      const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
      if (std::filesystem::exists(socket) || std::filesystem::exists(lock)) continue;
      const std::string display = ":" + std::to_string(n);
      pid_ = fork();
      if (pid_ == 0) {
        execl(binary.c_str(), binary.c_str(), display.c_str(), "-screen", "0", "1280x800x24",
              "-nolisten", "tcp", static_cast<char*>(nullptr));
        _exit(127);
      }
      for (int i = 0; i < 100 && !std::filesystem::exists(socket); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (waitpid(pid_, nullptr, WNOHANG) == pid_) {  // lost a race for the number
          pid_ = -1;
          break;
        }
      }
      if (pid_ > 0 && std::filesystem::exists(socket)) {
        display_ = display;
        return;
      }
      stop();
    }
  }
  ~PrivateXvfb() { stop(); }
  const std::string& display() const { return display_; }

 private:
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  pid_t pid_ = -1;
  std::string display_;
};

ui::ScreenConfig config() {
  ui::ScreenConfig c;
  c.width_px = kW;
  c.height_px = kH;
  c.width_mm = 344;
  c.height_mm = 194;
  return c;
}

// One attract frame on `display` (the window surface is read before the swap).
cv::Mat attract_frame(Display& display, int* samples = nullptr) {
  auto screens = Screens::create(config());
  EXPECT_TRUE(screens) << screens.error().message;
  if (!screens) return {};
  FrameModel m;
  m.state = kiosk::SessionState::kAttract;
  m.layout = ui::screen_layout(kiosk::SessionState::kAttract, config());
  m.time_s = 1.25;
  EXPECT_TRUE(display.begin_frame());
  if (samples) glGetIntegerv(GL_SAMPLES, samples);
  (*screens)->draw(m, display.width(), display.height(), display.flip_y());
  auto frame = display.read_frame();
  EXPECT_TRUE(frame) << frame.error().message;
  EXPECT_TRUE(display.end_frame());
  screens->reset();
  if (!frame) return {};
  cv::Mat bgr;
  cv::cvtColor(*frame, bgr, cv::COLOR_BGRA2BGR);
  return bgr;
}

TEST(WindowDisplay, WithoutDisplayItSaysSo) {
  ScopedEnv no_display("DISPLAY", nullptr);
  auto d = create_display("window", {kW, kH, 4});
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message, "window display: no X display ($DISPLAY is not set)");
  // Its input needs the window.
  auto in = create_touch_input("window", {});
  ASSERT_FALSE(in);
  EXPECT_NE(in.error().message.find("no window display is open"), std::string::npos)
      << in.error().message;
}

TEST(WindowDisplay, AttractInAnXvfbWindowMatchesTheOffscreenRender) {
  const std::optional<std::string> xvfb = find_xvfb();
  if (!xvfb) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb)";
  PrivateXvfb server(*xvfb);
  ASSERT_FALSE(server.display().empty()) << "Xvfb did not start on a free display";
  ScopedEnv display_env("DISPLAY", server.display().c_str());

  cv::Mat in_window;
  int samples = 0;  // the window's multisampling, where the X server's configs have it
  {
    // No multisampling on either side: X servers' multisampled configs resolve edges their own
    // way, and the comparison is about the frame reaching the window surface.
    auto d = create_display("window", {kW, kH, 0});
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_EQ((*d)->name(), "window");
    EXPECT_EQ((*d)->width(), kW);
    EXPECT_EQ((*d)->height(), kH);
    auto in = create_touch_input("window", {});
    ASSERT_TRUE(in) << in.error().message;
    in_window = attract_frame(**d, &samples);
    // A mouse drag with button 1 is finger 0; the window manager's close ends the input. Sent
    // from a second connection to the window under the pointer's name (the test's only one).
    ::Display* x = XOpenDisplay(server.display().c_str());
    ASSERT_NE(x, nullptr);
    ::Window root_return = 0, parent = 0, *children = nullptr;
    unsigned count = 0;
    XQueryTree(x, DefaultRootWindow(x), &root_return, &parent, &children, &count);
    ASSERT_EQ(count, 1u);
    const ::Window w = children[0];
    XFree(children);
    auto send = [&](XEvent e, long mask) {
      e.xany.window = w;
      e.xany.display = x;
      XSendEvent(x, w, False, mask, &e);
    };
    XEvent e{};
    e.xbutton.type = ButtonPress;
    e.xbutton.button = Button1;
    e.xbutton.x = 100;
    e.xbutton.y = 200;
    send(e, ButtonPressMask);
    e = {};
    e.xmotion.type = MotionNotify;
    e.xmotion.state = Button1Mask;
    e.xmotion.x = 150;
    e.xmotion.y = 210;
    send(e, Button1MotionMask);
    e = {};
    e.xbutton.type = ButtonRelease;
    e.xbutton.button = Button1;
    e.xbutton.x = 150;
    e.xbutton.y = 210;
    send(e, ButtonReleaseMask);
    XFlush(x);
    std::vector<InputEvent> events;
    for (int i = 0; i < 50 && events.size() < 3; ++i) {
      ASSERT_TRUE((*in)->poll(events, std::chrono::milliseconds(20)));
    }
    ASSERT_EQ(events.size(), 3u);
    EXPECT_EQ(events[0].kind, InputEvent::kDown);
    EXPECT_EQ(events[0].finger, 0);
    EXPECT_EQ(events[0].x, 100.0f);
    EXPECT_EQ(events[0].y, 200.0f);
    EXPECT_EQ(events[1].kind, InputEvent::kMove);
    EXPECT_EQ(events[1].x, 150.0f);
    EXPECT_EQ(events[2].kind, InputEvent::kUp);
    e = {};
    e.xclient.type = ClientMessage;
    e.xclient.message_type = XInternAtom(x, "WM_PROTOCOLS", False);
    e.xclient.format = 32;
    e.xclient.data.l[0] = static_cast<long>(XInternAtom(x, "WM_DELETE_WINDOW", False));
    send(e, 0);
    XFlush(x);
    bool alive = true;
    for (int i = 0; i < 50 && alive; ++i)
      alive = (*in)->poll(events, std::chrono::milliseconds(20));
    EXPECT_FALSE(alive);
    EXPECT_EQ((*in)->error(), "the window was closed");
    XCloseDisplay(x);
  }
  cv::Mat offscreen;
  {
    auto d = create_display("offscreen", {kW, kH, samples});
    ASSERT_TRUE(d) << d.error().message;
    offscreen = attract_frame(**d);
  }
  ASSERT_EQ(in_window.size(), cv::Size(kW, kH));
  ASSERT_EQ(offscreen.size(), cv::Size(kW, kH));
  // Not blank: the attract screen has many colours and strong contrast.
  cv::Scalar mean, stddev;
  cv::meanStdDev(in_window, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0);
  // The golden tolerance: a channel more than 24 levels off, at most 0.5 % of the pixels.
  cv::Mat diff, worst;
  cv::absdiff(in_window, offscreen, diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  worst = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  const double differing = cv::countNonZero(worst > 24) / double(kW * kH);
  if (const char* dump = std::getenv("CS_WINDOW_TEST_DUMP"); dump && *dump) {
    cv::imwrite(std::string(dump) + "/window.png", in_window);
    cv::imwrite(std::string(dump) + "/offscreen.png", offscreen);
    cv::imwrite(std::string(dump) + "/diff.png", worst > 24);
  }
  EXPECT_LE(differing, 0.005) << differing * 100 << " % of the pixels differ (window samples "
                              << samples << ")";
}

}  // namespace
}  // namespace cs::touch_ui
