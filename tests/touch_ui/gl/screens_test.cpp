// Golden screenshots: every screen rendered offscreen at 1920 x 1080 (the configured 344 x 194 mm
// screen) from fixed inputs, compared with docs/screens/NAME.png: a pixel differs when a channel
// is more than 24 levels away, and at most 0.5 % of the pixels may differ. CS_UPDATE_SCREENS=1
// rewrites the goldens (then look at every one).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware_host/claim_ticket.h"
#include "touch_ui/gl/display.h"
#include "touch_ui/gl/screens.h"
#include "ui_fixtures.h"

namespace cs::touch_ui {
namespace {

using kiosk::SessionState;

class ScreensTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Before the display: the preview renders on a context of its own.
    filament_ = std::make_unique<testing::FilamentToyPreview>(testing::filament_toy_preview());
    ASSERT_EQ(filament_->error, "");
    auto d = create_display("offscreen", {1920, 1080, 4});
    ASSERT_TRUE(d) << d.error().message;
    display_ = std::move(*d);
    auto s = Screens::create(config());
    ASSERT_TRUE(s) << s.error().message;
    screens_ = std::move(*s);
    screens_->set_drawing(testing::pig_drawing());
    screens_->set_viewfinder(testing::viewfinder_frame());
    const TriMesh head = testing::ellipsoid(460, 352 - 100, 95, 85, 60);
    screens_->set_live_mesh(head);
    ASSERT_TRUE(screens_->set_preview_mesh(testing::textured_pig_blob()));
    const auto dir = std::filesystem::temp_directory_path() / "cs_touch_ui_screens";
    std::filesystem::create_directories(dir);
    std::string error;
    ASSERT_GT(kiosk::write_qr_png("CREATURESHOP:K7Q-4M2", (dir / "qr.png").string(), 1, &error), 0)
        << error;
    ASSERT_TRUE(kiosk::write_thumbnail_png(testing::pig_drawing_path().string(),
                                           (dir / "thumb.png").string(), 256, &error))
        << error;
    screens_->set_ticket_images(cv::imread((dir / "qr.png").string(), cv::IMREAD_COLOR),
                                cv::imread((dir / "thumb.png").string(), cv::IMREAD_COLOR));
  }
  static void TearDownTestSuite() {
    filament_.reset();
    screens_.reset();
    display_.reset();
  }

  static cv::Mat render(const FrameModel& m) {
    EXPECT_TRUE(display_->begin_frame());
    screens_->draw(m, display_->width(), display_->height());
    EXPECT_TRUE(display_->end_frame());
    auto frame = display_->read_frame();
    EXPECT_TRUE(frame) << frame.error().message;
    cv::Mat bgr;
    cv::cvtColor(*frame, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }

  // Compares with the golden (or writes it when CS_UPDATE_SCREENS is set).
  static void check(const std::string& name, const FrameModel& m) {
    const cv::Mat frame = render(m);
    ASSERT_EQ(frame.cols, 1920);
    ASSERT_EQ(frame.rows, 1080);
    const auto golden_path =
        std::filesystem::path(CS_SOURCE_DIR) / "docs/screens" / (name + ".png");
    if (const char* update = std::getenv("CS_UPDATE_SCREENS"); update && *update) {
      std::filesystem::create_directories(golden_path.parent_path());
      ASSERT_TRUE(cv::imwrite(golden_path.string(), frame));
      return;
    }
    const cv::Mat golden = cv::imread(golden_path.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(golden.empty()) << "missing " << golden_path;
    ASSERT_EQ(golden.size(), frame.size());
    cv::Mat diff, worst;
    cv::absdiff(frame, golden, diff);
    cv::Mat channels[3];
    cv::split(diff, channels);
    cv::max(channels[0], channels[1], worst);
    cv::max(worst, channels[2], worst);
    const double differing = cv::countNonZero(worst > 24) / static_cast<double>(worst.total());
    EXPECT_LT(differing, 0.005) << name << ": " << differing * 100 << " % of pixels differ";
    if (differing >= 0.005) {
      cv::imwrite((std::filesystem::path(CS_BINARY_DIR) / (name + "_actual.png")).string(), frame);
    }
  }

  static ui::ScreenConfig config() { return {}; }  // 1920 x 1080, 344 x 194 mm

  static FrameModel model(SessionState state, double t = 1.0) {
    FrameModel m;
    m.state = state;
    m.time_s = t;
    m.layout = layout_for(state, config());
    return m;
  }

  // The pig's annotations in uilogic's annotate controller, with `tool` and one edit (so that
  // undo is live).
  static FrameModel annotate_model(ui::Tool tool) {
    const cv::Mat drawing = testing::pig_drawing();
    ui::AnnotateController controller(config(), drawing, drawing.cols, drawing.rows,
                                      testing::pig_annotations());
    controller.editor().set_thickness(1.3);
    controller.set_tool(tool);
    FrameModel m;
    m.state = SessionState::kAnnotate;
    m.time_s = 0.5;
    m.layout = controller.layout();
    m.annotations = controller.live_annotations();
    m.annotate = controller.view();
    m.can_undo = controller.editor().can_undo();
    return m;
  }

  static std::unique_ptr<Display> display_;
  static std::unique_ptr<Screens> screens_;
  static std::unique_ptr<testing::FilamentToyPreview> filament_;
};
std::unique_ptr<Display> ScreensTest::display_;
std::unique_ptr<Screens> ScreensTest::screens_;
std::unique_ptr<testing::FilamentToyPreview> ScreensTest::filament_;

TEST_F(ScreensTest, Attract) { check("attract", model(SessionState::kAttract)); }

TEST_F(ScreensTest, Capture) { check("capture", model(SessionState::kCapture)); }

TEST_F(ScreensTest, Annotate) { check("annotate", annotate_model(ui::Tool::kOutline)); }

// The plane tool shows the selected part's rotated circle; the midline tool its dots.
TEST_F(ScreensTest, AnnotatePlane) { check("annotate_plane", annotate_model(ui::Tool::kPlane)); }
TEST_F(ScreensTest, AnnotateMidline) {
  check("annotate_midline", annotate_model(ui::Tool::kMidline));
}

TEST_F(ScreensTest, AnnotateIdleCountdown) {
  FrameModel m = annotate_model(ui::Tool::kOutline);
  m.idle_seconds_left = 7;
  check("annotate_countdown", m);
}

TEST_F(ScreensTest, Build) {
  FrameModel m = model(SessionState::kBuild, 2.0);
  check("build", m);
}

TEST_F(ScreensTest, Preview) {
  FrameModel m = model(SessionState::kPreview);
  m.turntable_yaw = 0.6f;
  check("preview", m);
}

// A filament printer: the turntable on the left, on the right the toy in its filament colours
// (the paint stage's filament_preview.png, its filament panel), the caption and the swatches.
TEST_F(ScreensTest, PreviewWithTheFilamentColours) {
  ASSERT_TRUE(screens_->set_preview_mesh(filament_->toy));
  // As TouchUi crops it: without the image's divider column, square.
  const cv::Mat panel =
      filament_->image(cv::Rect(filament_->panel_px + 1, filament_->panel_top + 1,
                                filament_->panel_px - 2, filament_->panel_px - 2));
  const cv::Scalar bg = filament_->background;
  screens_->set_filament_preview(
      panel, rgb((static_cast<uint32_t>(bg[2]) << 16) | (static_cast<uint32_t>(bg[1]) << 8) |
                 static_cast<uint32_t>(bg[0])));
  FrameModel m = model(SessionState::kPreview);
  m.turntable_yaw = 0.5f;
  for (const Filament& f : filament_->used)
    m.filament_swatches.push_back({f.name, {f.srgb[0], f.srgb[1], f.srgb[2], 255}});
  ASSERT_EQ(m.filament_swatches.size(), 4u);  // red, blue, green, yellow; white is not used
  m.layout = ui::preview_layout(config(), 4);
  const cv::Mat frame = render(m);
  // The panel shows the image: its centre pixel is the image's, within the scaling's blur.
  const ui::Element* p = m.layout.find("filament_panel");
  ASSERT_NE(p, nullptr);
  const cv::Vec3b on_screen = frame.at<cv::Vec3b>(static_cast<int>(p->rect.centre().y()),
                                                  static_cast<int>(p->rect.centre().x()));
  const cv::Vec3b in_image = panel.at<cv::Vec3b>(panel.rows / 2, panel.cols / 2);
  EXPECT_LT(cv::norm(cv::Vec3f(on_screen) - cv::Vec3f(in_image)), 30.0);
  // Each swatch is its filament's colour.
  for (int k = 0; k < 4; ++k) {
    const ui::Element* s = m.layout.find("filament_swatch_" + std::to_string(k));
    ASSERT_NE(s, nullptr);
    const cv::Vec3b px = frame.at<cv::Vec3b>(static_cast<int>(s->rect.y + s->rect.h / 5),
                                             static_cast<int>(s->rect.centre().x()));
    const auto& c = filament_->used[k].srgb;
    EXPECT_LT(cv::norm(cv::Vec3f(px) - cv::Vec3f(c[2], c[1], c[0])), 12.0) << k;
  }
  check("preview_filament", m);
  screens_->set_filament_preview({}, rgb(0xFFFFFF));
  ASSERT_TRUE(screens_->set_preview_mesh(testing::textured_pig_blob()));
}

TEST_F(ScreensTest, Print) {
  FrameModel m = model(SessionState::kPrint, 0.8);
  check("print", m);
}

TEST_F(ScreensTest, PrintConfirmOverThePreview) {
  FrameModel m = model(SessionState::kPreview);
  m.turntable_yaw = 0.6f;
  m.print_confirm = ui::print_confirm_layout(config());
  check("print_confirm", m);
}

TEST_F(ScreensTest, Ticket) {
  FrameModel m = model(SessionState::kTicket);
  m.claim_code = "K7Q-4M2";
  m.ready_time = "15:40";
  check("ticket", m);
}

TEST_F(ScreensTest, StaffPinPad) {
  FrameModel m = model(SessionState::kAttract);
  m.pin_pad = ui::pin_pad_layout(config());
  m.pin_digits = "12";
  check("staff_pin", m);
}

TEST_F(ScreensTest, Staff) {
  FrameModel m = model(SessionState::kStaff);
  m.staff_jobs = {"#14  K7Q-4M2  waiting for approval", "#13  P2X-9RT  printing",
                  "#12  HH4-7QA  done"};
  check("staff", m);
}

// Each job with its toy's checks (SessionView::staff_job_toys): the job line moves up and a
// second line says how far it tilts before it tips, whether it has a plinth, and in red which
// small parts could break off; a job without checks keeps its single line.
TEST_F(ScreensTest, StaffWithToyChecks) {
  FrameModel m = model(SessionState::kStaff);
  m.staff_jobs = {"#14  K7Q-4M2  waiting for approval", "#13  P2X-9RT  printing",
                  "#12  HH4-7QA  done"};
  printer::ToyChecks pig, girl;
  pig.tipping_angle_deg = 14.2;
  pig.small_parts = {"ear_left", "tail"};
  girl.tipping_angle_deg = 10.4;
  girl.plinth = true;
  m.staff_job_toys = {pig, girl, {}};
  const cv::Mat frame = render(m);
  // Red ink (kRed, BGR 5B 54 F2) on row 0's second line, none on row 2's (no checks).
  auto red_pixels = [&](int row) {
    const ui::Rect& r = m.layout.find("job_" + std::to_string(row))->rect;
    const cv::Mat band = frame(cv::Rect(r.x, r.y + r.h / 2, r.w, r.h / 2));
    cv::Mat red;
    cv::inRange(band, cv::Scalar(60, 50, 200), cv::Scalar(120, 110, 255), red);
    return cv::countNonZero(red);
  };
  EXPECT_GT(red_pixels(0), 50);
  EXPECT_EQ(red_pixels(1), 0);  // stands, on a plinth, nothing small
  EXPECT_EQ(red_pixels(2), 0);
  check("staff_toy_checks", m);
}

// A filament printer's staff screen: each job's line ends in what it prints (its build's
// filament panel), a job without one (IPP, not rendered) in nothing.
TEST_F(ScreensTest, StaffWithFilamentPreviews) {
  cv::Mat panel;
  cv::resize(filament_->image(cv::Rect(filament_->panel_px + 1, filament_->panel_top + 1,
                                       filament_->panel_px - 2, filament_->panel_px - 2)),
             panel, {128, 128}, 0, 0, cv::INTER_AREA);
  screens_->set_staff_previews({panel, {}, panel});
  FrameModel m = model(SessionState::kStaff);
  m.staff_jobs = {"#14  K7Q-4M2  waiting for approval", "#13  P2X-9RT  printing",
                  "#12  HH4-7QA  done"};
  const cv::Mat frame = render(m);
  const ui::Element* row0 = m.layout.find("job_0");
  ASSERT_NE(row0, nullptr);
  const ui::Rect& r = row0->rect;
  const cv::Vec3b thumb = frame.at<cv::Vec3b>(r.y + r.h / 2, r.x + r.w - r.h / 2);
  EXPECT_GT(cv::norm(cv::Vec3f(thumb) - cv::Vec3f(255, 255, 255)), 60.0);  // not the white row
  check("staff_filament", m);
  screens_->set_staff_previews({});
}

// A message from the daemon is shown on the screen it is for.
TEST_F(ScreensTest, PreviewWithMessage) {
  FrameModel m = model(SessionState::kPreview);
  m.turntable_yaw = 0.6f;
  m.message = "Today's prints are all used up";
  check("preview_message", m);
}

}  // namespace
}  // namespace cs::touch_ui
