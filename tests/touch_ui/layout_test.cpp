// Screen layouts: 15 mm touch targets on the configured screen, the daemon's button regions
// (screen_button_at) exactly where the layout puts those buttons, the drawing viewport mapping.
#include <gtest/gtest.h>

#include "session/session_ui.h"
#include "touch_ui/layout.h"

namespace cs::ui {
namespace {

using kiosk::kAllSessionStates;

const ScreenConfig kScreens[] = {
    {},                            // default: 1920 x 1080 on 344 x 194 mm
    {1280, 800, 217, 136, 15.0},   // 10.1" panel
    {3840, 2160, 597, 336, 15.0},  // 27" 4K
    {1920, 1200, 518, 324, 15.0},  // 24" WUXGA
};

std::vector<ScreenLayout> all_layouts(const ScreenConfig& c) {
  std::vector<ScreenLayout> out;
  for (SessionState s : kAllSessionStates) out.push_back(screen_layout(s, c));
  PartListView parts;
  for (int i = 0; i < 9; ++i) parts.names.push_back("part_" + std::to_string(i + 1));
  for (int selected : {0, 4, 8}) {
    parts.selected = selected;
    out.push_back(annotate_layout(c, 800, 600, parts));
    out.push_back(annotate_layout(c, 600, 900, parts));
  }
  out.push_back(pin_pad_layout(c));
  out.push_back(print_confirm_layout(c));
  for (int colours = 1; colours <= 5; ++colours) out.push_back(preview_layout(c, colours));
  return out;
}

// The topmost element under the point that reports an action to the daemon.
UiAction action_at(const ScreenLayout& l, int x, int y) {
  for (auto it = l.elements.rbegin(); it != l.elements.rend(); ++it)
    if (it->action != UiAction::kNone && it->rect.contains(x, y)) return it->action;
  return UiAction::kNone;
}

TEST(Layout, EveryTouchTargetIsAtLeast15MillimetresOnEveryScreen) {
  for (const ScreenConfig& c : kScreens)
    for (const ScreenLayout& l : all_layouts(c)) {
      const std::vector<std::string> v = violations(l, c);
      EXPECT_TRUE(v.empty()) << c.width_px << "x" << c.height_px << " " << kiosk::to_string(l.state)
                             << ": " << (v.empty() ? "" : v.front());
    }
  // A screen too small for it says so.
  ScreenConfig tiny{800, 480, 154, 86, 15.0};
  EXPECT_FALSE(violations(annotate_layout(tiny, 800, 600, {{"body"}, 0}), tiny).empty());
}

TEST(Layout, DaemonButtonRegionsAreWhereTheLayoutPutsThoseButtons) {
  for (const ScreenConfig& c : kScreens)
    for (SessionState s : kAllSessionStates) {
      if (s == SessionState::kStaff) continue;  // the staff screen's buttons are the UI's own
      const ScreenLayout l = screen_layout(s, c);
      int mismatches = 0;
      for (int y = 0; y < c.height_px; y += 3)
        for (int x = 0; x < c.width_px; x += 3)
          if (action_at(l, x, y) != kiosk::screen_button_at(s, x, y, c.width_px, c.height_px))
            ++mismatches;
      // The region borders, pixel exact.
      for (int x = 0; x < c.width_px; ++x)
        for (int y :
             {static_cast<int>(0.15 * c.height_px) - 1, static_cast<int>(0.15 * c.height_px),
              static_cast<int>(0.8 * c.height_px) - 1, static_cast<int>(0.8 * c.height_px),
              static_cast<int>(0.8 * c.height_px) + 1, c.height_px - 1})
          if (action_at(l, x, y) != kiosk::screen_button_at(s, x, y, c.width_px, c.height_px))
            ++mismatches;
      EXPECT_EQ(mismatches, 0) << c.width_px << "x" << c.height_px << " " << kiosk::to_string(s);
    }
}

TEST(Layout, AnnotateScreenHasEveryElementInsideTheScreenWithoutOverlaps) {
  for (const ScreenConfig& c : kScreens) {
    const ScreenLayout l = annotate_layout(c, 800, 600, {{"body", "head", "part_3"}, 1});
    for (const char* id :
         {"close", "staff", "tool_outline", "tool_plane", "tool_landmarks", "tool_midline", "undo",
          "part_0", "part_1", "add_part", "make_twin", "drawing", "live_view", "thickness",
          "depth_back", "depth_front", "retake", "make_it", "message"})
      EXPECT_NE(l.find(id), nullptr) << id;
    // Parts beyond the window (small screens) are reached by selecting; the selected one shows.
    EXPECT_EQ(l.find("part_2") != nullptr, max_visible_parts(c) >= 3);
    ASSERT_NE(l.find("part_1"), nullptr);
    EXPECT_EQ(l.find("part_1")->icon, "part_selected");
    EXPECT_EQ(l.find("part_1")->label, "head");
    for (const Element& e : l.elements) {
      EXPECT_GE(e.rect.x, 0) << e.id;
      EXPECT_GE(e.rect.y, 0) << e.id;
      EXPECT_LE(e.rect.x + e.rect.w, c.width_px) << e.id;
      EXPECT_LE(e.rect.y + e.rect.h, c.height_px) << e.id;
      if (e.kind == ElementKind::kButton) {
        EXPECT_FALSE(e.label.empty()) << e.id;
        EXPECT_FALSE(e.icon.empty()) << e.id;
      }
    }
    // Nothing a finger can touch overlaps anything else on this screen.
    for (size_t i = 0; i < l.elements.size(); ++i)
      for (size_t j = i + 1; j < l.elements.size(); ++j) {
        const Rect& a = l.elements[i].rect;
        const Rect& b = l.elements[j].rect;
        const bool overlap =
            a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
        EXPECT_FALSE(overlap) << l.elements[i].id << " / " << l.elements[j].id;
      }
  }
}

TEST(Layout, DrawingViewportFitsTheDrawingAndMapsBothWays) {
  const ScreenConfig c;
  for (auto [w, h] : {std::pair{800, 600}, {600, 900}, {4096, 1024}}) {
    const ScreenLayout l = annotate_layout(c, w, h, {{"body"}, 0});
    ASSERT_TRUE(l.drawing);
    const DrawingViewport& vp = *l.drawing;
    // Uniform scale, the whole drawing inside the viewport, touching it on one axis.
    EXPECT_GE(vp.image_rect.x, vp.rect.x);
    EXPECT_GE(vp.image_rect.y, vp.rect.y);
    EXPECT_LE(vp.image_rect.x + vp.image_rect.w, vp.rect.x + vp.rect.w + 1);
    EXPECT_LE(vp.image_rect.y + vp.image_rect.h, vp.rect.y + vp.rect.h + 1);
    EXPECT_TRUE(std::abs(w * vp.scale - vp.rect.w) < 1.0 ||
                std::abs(h * vp.scale - vp.rect.h) < 1.0);
    const Eigen::Vector2d p(w * 0.3, h * 0.7);
    EXPECT_LT((vp.to_image(vp.to_screen(p)) - p).norm(), 1e-9);
    EXPECT_LT((vp.to_screen({0, 0}) - Eigen::Vector2d(vp.offset_x, vp.offset_y)).norm(), 1e-9);
    EXPECT_LT((vp.to_screen({1.0 * w, 1.0 * h}) -
               Eigen::Vector2d(vp.offset_x + w * vp.scale, vp.offset_y + h * vp.scale))
                  .norm(),
              1e-9);
    EXPECT_TRUE(vp.contains_image_point({0, 0}));
    EXPECT_FALSE(vp.contains_image_point({-0.1, 5}));
    // A tap at the centre of the viewport hits the drawing.
    const Element* hit = l.hit(vp.rect.centre().x(), vp.rect.centre().y());
    ASSERT_NE(hit, nullptr);
    EXPECT_EQ(hit->id, "drawing");
  }
}

TEST(Layout, PartListShowsAWindowHoldingTheSelectedPart) {
  const ScreenConfig c;
  const int visible = max_visible_parts(c);
  ASSERT_GE(visible, 3);
  PartListView parts;
  for (int i = 0; i < 20; ++i) parts.names.push_back("p" + std::to_string(i));
  for (int selected : {0, 7, 19}) {
    parts.selected = selected;
    const ScreenLayout l = annotate_layout(c, 800, 600, parts);
    EXPECT_NE(l.find("part_" + std::to_string(selected)), nullptr);
    int shown = 0;
    for (const Element& e : l.elements) shown += e.id.rfind("part_", 0) == 0;
    EXPECT_EQ(shown, visible);
  }
}

TEST(Layout, PinPadHasTenDigitsClearOkAndBack) {
  const ScreenLayout l = pin_pad_layout(ScreenConfig{});
  EXPECT_TRUE(l.pin_pad);
  for (int d = 0; d <= 9; ++d) EXPECT_NE(l.find("pin_" + std::to_string(d)), nullptr);
  ASSERT_NE(l.find("pin_ok"), nullptr);
  EXPECT_EQ(l.find("pin_ok")->action, UiAction::kStaffPin);
  EXPECT_NE(l.find("pin_clear"), nullptr);
  EXPECT_NE(l.find("pin_close"), nullptr);
}

TEST(Layout, PrintConfirmHasYesAndNotYetSideBySideInsideTheCard) {
  for (const ScreenConfig& c : kScreens) {
    const ScreenLayout l = print_confirm_layout(c);
    const Element* yes = l.find("print_yes");
    const Element* no = l.find("print_no");
    const Element* card = l.find("print_card");
    ASSERT_TRUE(yes && no && card);
    EXPECT_EQ(yes->action, UiAction::kPrint);
    EXPECT_EQ(no->action, UiAction::kNone);
    EXPECT_EQ(yes->label, "Yes, print");
    EXPECT_EQ(no->label, "Not yet");
    EXPECT_LT(no->rect.x + no->rect.w, yes->rect.x);  // apart, "Not yet" on the left
    for (const Element* b : {yes, no}) {
      EXPECT_GE(b->rect.x, card->rect.x);
      EXPECT_LE(b->rect.x + b->rect.w, card->rect.x + card->rect.w);
      EXPECT_LE(b->rect.y + b->rect.h, card->rect.y + card->rect.h);
      EXPECT_EQ(l.hit(b->rect.centre().x(), b->rect.centre().y()), b);
    }
  }
}

// A filament printer's preview: the turntable on the left half, the caption, the square panel
// and one swatch per colour on the right, all above the bottom bar; the buttons stay where the
// daemon expects them, and 0 colours is the plain preview.
TEST(Layout, FilamentPreviewPutsTheTurntableLeftAndWhatWillPrintRight) {
  for (const ScreenConfig& c : kScreens) {
    const ScreenLayout plain = screen_layout(SessionState::kPreview, c);
    ASSERT_EQ(preview_layout(c, 0).elements.size(), plain.elements.size());
    for (int colours = 1; colours <= 5; ++colours) {
      const ScreenLayout l = preview_layout(c, colours);
      const Element* tt = l.find("turntable");
      const Element* panel = l.find("filament_panel");
      const Element* caption = l.find("filament_caption");
      ASSERT_TRUE(tt && panel && caption);
      EXPECT_EQ(caption->label, "This is how it will print: " + std::to_string(colours) +
                                    (colours == 1 ? " colour" : " colours"));
      EXPECT_LE(tt->rect.x + tt->rect.w, c.width_px / 2);
      EXPECT_GE(panel->rect.x, c.width_px / 2);
      EXPECT_EQ(panel->rect.w, panel->rect.h);
      EXPECT_GT(panel->rect.h, plain.find("turntable")->rect.h / 2);  // big enough to see
      EXPECT_GE(panel->rect.y, caption->rect.y + caption->rect.h);
      for (int k = 0; k < colours; ++k) {
        const Element* s = l.find("filament_swatch_" + std::to_string(k));
        ASSERT_NE(s, nullptr);
        EXPECT_GE(s->rect.y, panel->rect.y + panel->rect.h);
        EXPECT_LE(s->rect.y + s->rect.h, static_cast<int>(0.8 * c.height_px));  // above the bar
        EXPECT_GE(s->rect.x, c.width_px / 2);
        EXPECT_LE(s->rect.x + s->rect.w, c.width_px);
        EXPECT_GE(s->rect.w, s->rect.h);  // room for the name
        if (k > 0) {
          const Element* before = l.find("filament_swatch_" + std::to_string(k - 1));
          EXPECT_LT(before->rect.x + before->rect.w, s->rect.x);
        }
      }
      EXPECT_EQ(l.find("filament_swatch_" + std::to_string(colours)), nullptr);
      for (const char* id : {"change", "print", "staff"}) {
        ASSERT_NE(l.find(id), nullptr) << id;
        EXPECT_EQ(l.find(id)->rect.x, plain.find(id)->rect.x) << id;
        EXPECT_EQ(l.find(id)->rect.y, plain.find(id)->rect.y) << id;
        EXPECT_EQ(l.find(id)->rect.w, plain.find(id)->rect.w) << id;
      }
      // The panel and the swatches are pictures, not buttons: nothing to hit there.
      EXPECT_EQ(l.hit(panel->rect.centre().x(), panel->rect.centre().y()), nullptr);
    }
  }
}

}  // namespace
}  // namespace cs::ui
