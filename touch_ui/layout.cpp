#include "touch_ui/layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cs::ui {
namespace {

// The region [x0 W, x1 W) x [y0 H, y1 H) exactly as screen_button_at tests integer pixels.
Rect region(const ScreenConfig& c, double x0, double y0, double x1, double y1) {
  const int ax = static_cast<int>(std::ceil(x0 * c.width_px));
  const int ay = static_cast<int>(std::ceil(y0 * c.height_px));
  const int bx = static_cast<int>(std::ceil(x1 * c.width_px));
  const int by = static_cast<int>(std::ceil(y1 * c.height_px));
  return {ax, ay, bx - ax, by - ay};
}

// Side of a square touch target: a little over the minimum, so rounding never undercuts it.
int target_px(const ScreenConfig& c) {
  const double per_mm = std::max(c.px_per_mm_x(), c.px_per_mm_y());
  return static_cast<int>(std::ceil((c.min_target_mm + 1.0) * per_mm));
}
int gap_px(const ScreenConfig& c) {
  return std::max(2, static_cast<int>(std::lround(1.5 * c.px_per_mm())));
}

Element button(std::string id, Rect r, std::string label, std::string icon,
               UiAction action = UiAction::kNone) {
  Element e;
  e.id = std::move(id);
  e.kind = ElementKind::kButton;
  e.rect = r;
  e.label = std::move(label);
  e.icon = std::move(icon);
  e.action = action;
  return e;
}
Element area(std::string id, ElementKind kind, Rect r, std::string label = {}) {
  Element e;
  e.id = std::move(id);
  e.kind = kind;
  e.rect = r;
  e.label = std::move(label);
  return e;
}

void add_corners(ScreenLayout& l, const ScreenConfig& c, bool with_close) {
  if (with_close)
    l.elements.push_back(
        button("close", region(c, 0, 0, 0.15, 0.15), "Stop", "close", UiAction::kCancel));
  if (l.state != SessionState::kBuild)
    l.elements.push_back(area("staff", ElementKind::kHoldArea, region(c, 0.85, 0, 1, 0.15)));
}

Rect inset(Rect r, int by) { return {r.x + by, r.y + by, r.w - 2 * by, r.h - 2 * by}; }

// The band between the top and bottom bars, inset by the gap.
Rect middle(const ScreenConfig& c) {
  const Rect top = region(c, 0, 0, 1, 0.15);
  const Rect bottom = region(c, 0, 0.8, 1, 1);
  const int g = gap_px(c);
  return {g, top.h + g, c.width_px - 2 * g, bottom.y - top.h - 2 * g};
}

}  // namespace

Eigen::Vector2d DrawingViewport::to_image(const Eigen::Vector2d& screen) const {
  return {(screen.x() - offset_x) / scale, (screen.y() - offset_y) / scale};
}
Eigen::Vector2d DrawingViewport::to_screen(const Eigen::Vector2d& image) const {
  return {offset_x + image.x() * scale, offset_y + image.y() * scale};
}
bool DrawingViewport::contains_image_point(const Eigen::Vector2d& p) const {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= image_width && p.y() <= image_height;
}

const Element* ScreenLayout::find(const std::string& id) const {
  for (const Element& e : elements)
    if (e.id == id) return &e;
  return nullptr;
}

const Element* ScreenLayout::hit(double x, double y) const {
  // Later elements are on top.
  for (auto it = elements.rbegin(); it != elements.rend(); ++it) {
    const bool target = it->touch_target() || it->kind == ElementKind::kHoldArea ||
                        it->kind == ElementKind::kViewport || it->kind == ElementKind::kView3d;
    if (target && it->rect.contains(x, y)) return &*it;
  }
  return nullptr;
}

ScreenLayout screen_layout(SessionState state, const ScreenConfig& c) {
  ScreenLayout l;
  l.state = state;
  const Rect mid = middle(c);
  const Rect bottom = region(c, 0, 0.8, 1, 1);
  switch (state) {
    case SessionState::kAttract:
      l.elements.push_back(
          button("touch", {0, 0, c.width_px, c.height_px}, "Touch me", "hand", UiAction::kTouch));
      l.elements.push_back(area("title", ElementKind::kText, mid, "Make your drawing 3D!"));
      add_corners(l, c, false);
      break;
    case SessionState::kCapture:
      l.elements.push_back(area("viewfinder", ElementKind::kViewport, mid));
      l.elements.push_back(area("guidance", ElementKind::kText,
                                {mid.x, bottom.y, region(c, 0, 0, 0.375, 1).w - mid.x, bottom.h},
                                "Hold up your drawing"));
      l.elements.push_back(
          button("shutter", region(c, 0.375, 0.8, 0.625, 1), "Snap", "camera", UiAction::kShutter));
      add_corners(l, c, true);
      break;
    case SessionState::kAnnotate:
      return annotate_layout(c, 0, 0, {});
    case SessionState::kBuild:
      l.elements.push_back(area("progress", ElementKind::kText, mid, "Making your creature"));
      break;
    case SessionState::kPreview:
      return preview_layout(c, 0);
    case SessionState::kPrint:
      l.elements.push_back(area("progress", ElementKind::kText, mid, "Sending to the printer"));
      add_corners(l, c, false);
      break;
    case SessionState::kTicket: {
      const int side = std::min(mid.h, mid.w / 2);
      l.elements.push_back(area("qr", ElementKind::kImage, {mid.x, mid.y, side, side}));
      l.elements.push_back(area("claim_code", ElementKind::kText,
                                {mid.x + side + gap_px(c), mid.y, mid.w - side - gap_px(c), side},
                                "Your code"));
      l.elements.push_back(
          button("done", region(c, 0.375, 0.8, 0.625, 1), "Done", "check", UiAction::kDone));
      add_corners(l, c, false);
      break;
    }
    case SessionState::kStaff: {
      // Job rows (text) with cancel / reprint / approve buttons; exit in the bottom bar.
      const int t = target_px(c), g = gap_px(c);
      const int rows = std::max(0, (mid.h + g) / (t + g));
      const int buttons_w = 3 * t + 2 * g;
      for (int i = 0; i < rows; ++i) {
        const int y = mid.y + i * (t + g);
        const std::string n = std::to_string(i);
        l.elements.push_back(
            area("job_" + n, ElementKind::kText, {mid.x, y, mid.w - buttons_w - g, t}));
        const int bx = mid.x + mid.w - buttons_w;
        l.elements.push_back(button("job_" + n + "_cancel", {bx, y, t, t}, "Cancel", "cross",
                                    UiAction::kStaffCommand));
        l.elements.push_back(button("job_" + n + "_reprint", {bx + t + g, y, t, t}, "Again",
                                    "repeat", UiAction::kStaffCommand));
        l.elements.push_back(button("job_" + n + "_approve", {bx + 2 * (t + g), y, t, t}, "OK",
                                    "check", UiAction::kStaffCommand));
      }
      l.elements.push_back(button("staff_exit", region(c, 0.375, 0.8, 0.625, 1), "Exit", "exit",
                                  UiAction::kStaffCommand));
      break;
    }
  }
  return l;
}

int max_visible_parts(const ScreenConfig& c) {
  const Rect mid = middle(c);
  const int t = target_px(c), g = gap_px(c);
  // The column holds the part buttons, then "add part" and "make a twin".
  return std::max(1, (mid.h + g) / (t + g) - 2);
}

ScreenLayout annotate_layout(const ScreenConfig& c, int image_width, int image_height,
                             const PartListView& parts) {
  ScreenLayout l;
  l.state = SessionState::kAnnotate;
  const int t = target_px(c), g = gap_px(c);
  const Rect top = region(c, 0, 0, 1, 0.15);
  const Rect close = region(c, 0, 0, 0.15, 0.15);
  const Rect staff = region(c, 0.85, 0, 1, 0.15);
  const Rect mid = middle(c);

  // Top bar between the corners: the four tools, then undo at the right end.
  {
    const int bar_x0 = close.w + g, bar_x1 = staff.x - g;
    const int h = std::max(t, top.h - 2 * g);
    const int y = std::max(0, (top.h - h) / 2);
    const int w = std::max(t, (bar_x1 - bar_x0 - 5 * g) / 6);
    struct Tool {
      const char* id;
      const char* label;
      const char* icon;
    };
    const Tool tools[] = {{"tool_outline", "Outline", "outline"},
                          {"tool_plane", "Turn", "plane"},
                          {"tool_landmarks", "Eyes", "landmarks"},
                          {"tool_midline", "Middle", "midline"}};
    int x = bar_x0;
    for (const Tool& tool : tools) {
      l.elements.push_back(button(tool.id, {x, y, w, h}, tool.label, tool.icon));
      x += w + g;
    }
    l.elements.push_back(button("undo", {bar_x1 - w, y, w, h}, "Undo", "undo"));
  }

  // Left column: the part list window, then add part and make a twin.
  const int column_w = std::max(t, close.w - 2 * g);
  {
    const int visible = max_visible_parts(c);
    const int n = static_cast<int>(parts.names.size());
    int first = 0;
    if (n > visible) first = std::clamp(parts.selected - visible / 2, 0, n - visible);
    int y = mid.y;
    for (int i = first; i < std::min(n, first + visible); ++i) {
      Element e = button("part_" + std::to_string(i), {mid.x, y, column_w, t}, parts.names[i],
                         i == parts.selected ? "part_selected" : "part");
      l.elements.push_back(e);
      y += t + g;
    }
    const int y_add = mid.y + mid.h - 2 * t - g;
    l.elements.push_back(button("add_part", {mid.x, y_add, column_w, t}, "New part", "plus"));
    l.elements.push_back(button("make_twin", {mid.x, y_add + t + g, column_w, t}, "Twin", "twin"));
  }

  // Right panel: the live 3D view above the thickness slider and depth -/+.
  const int panel_w = static_cast<int>(std::lround(0.3 * c.width_px));
  const Rect panel{mid.x + mid.w - panel_w, mid.y, panel_w, mid.h};
  {
    const int controls_h = 2 * t + g;
    l.elements.push_back(area("live_view", ElementKind::kView3d,
                              {panel.x, panel.y, panel.w, panel.h - controls_h - g}));
    const int y_slider = panel.y + panel.h - controls_h;
    Element slider =
        area("thickness", ElementKind::kSlider, {panel.x, y_slider, panel.w, t}, "Fat");
    slider.icon = "thickness";
    l.elements.push_back(slider);
    const int y_depth = y_slider + t + g;
    const int half = (panel.w - g) / 2;
    l.elements.push_back(button("depth_back", {panel.x, y_depth, half, t}, "Back", "depth_minus"));
    l.elements.push_back(button("depth_front", {panel.x + half + g, y_depth, panel.w - half - g, t},
                                "Front", "depth_plus"));
  }

  // The drawing viewport between the column and the panel, the drawing fitted into it.
  {
    const int x0 = mid.x + column_w + g, x1 = panel.x - g;
    DrawingViewport vp;
    vp.rect = {x0, mid.y, x1 - x0, mid.h};
    vp.image_width = image_width;
    vp.image_height = image_height;
    if (image_width > 0 && image_height > 0 && !vp.rect.empty()) {
      vp.scale = std::min(static_cast<double>(vp.rect.w) / image_width,
                          static_cast<double>(vp.rect.h) / image_height);
      const double w = image_width * vp.scale, h = image_height * vp.scale;
      vp.offset_x = vp.rect.x + 0.5 * (vp.rect.w - w);
      vp.offset_y = vp.rect.y + 0.5 * (vp.rect.h - h);
      vp.image_rect = {static_cast<int>(std::floor(vp.offset_x)),
                       static_cast<int>(std::floor(vp.offset_y)), static_cast<int>(std::ceil(w)),
                       static_cast<int>(std::ceil(h))};
    }
    l.elements.push_back(area("drawing", ElementKind::kViewport, vp.rect));
    l.drawing = vp;
  }

  // Bottom bar: retake (left quarter), message in the middle, make it (right quarter).
  l.elements.push_back(
      button("retake", region(c, 0, 0.8, 0.25, 1), "Again", "camera", UiAction::kRetake));
  {
    const Rect left = region(c, 0, 0.8, 0.25, 1), right = region(c, 0.75, 0.8, 1, 1);
    l.elements.push_back(
        area("message", ElementKind::kText,
             inset({left.x + left.w, left.y, right.x - left.x - left.w, left.h}, g)));
  }
  l.elements.push_back(
      button("make_it", region(c, 0.75, 0.8, 1, 1), "Make it", "magic", UiAction::kMakeIt));
  l.elements.push_back(button("close", close, "Stop", "close", UiAction::kCancel));
  l.elements.push_back(area("staff", ElementKind::kHoldArea, staff));
  return l;
}

ScreenLayout pin_pad_layout(const ScreenConfig& c) {
  ScreenLayout l;
  l.state = SessionState::kStaff;
  l.pin_pad = true;
  const int t = target_px(c), g = gap_px(c);
  const Rect mid = middle(c);
  // 4 rows x 3 columns: 1-9, then clear 0 ok; the display row above.
  const int side = std::max(t, std::min((mid.h - 4 * g) / 5, (mid.w - 2 * g) / 3));
  const int pad_w = 3 * side + 2 * g;
  const int x0 = mid.x + (mid.w - pad_w) / 2;
  const int y0 = mid.y + std::max(0, (mid.h - (5 * side + 4 * g)) / 2);
  l.elements.push_back(area("pin_display", ElementKind::kText, {x0, y0, pad_w, side}));
  auto cell = [&](int row, int col) {
    return Rect{x0 + col * (side + g), y0 + (row + 1) * (side + g), side, side};
  };
  for (int d = 1; d <= 9; ++d) {
    const std::string s = std::to_string(d);
    l.elements.push_back(button("pin_" + s, cell((d - 1) / 3, (d - 1) % 3), s, ""));
  }
  l.elements.push_back(button("pin_clear", cell(3, 0), "Clear", "backspace"));
  l.elements.push_back(button("pin_0", cell(3, 1), "0", ""));
  l.elements.push_back(button("pin_ok", cell(3, 2), "OK", "check", UiAction::kStaffPin));
  l.elements.push_back(button("pin_close", region(c, 0, 0, 0.15, 0.15), "Back", "close"));
  return l;
}

ScreenLayout preview_layout(const ScreenConfig& c, int filament_colours) {
  ScreenLayout l;
  l.state = SessionState::kPreview;
  const Rect mid = middle(c);
  if (filament_colours <= 0) {
    l.elements.push_back(area("turntable", ElementKind::kView3d, mid));
  } else {
    const int g = gap_px(c);
    const int half = (mid.w - g) / 2;
    l.elements.push_back(area("turntable", ElementKind::kView3d, {mid.x, mid.y, half, mid.h}));
    const Rect right{mid.x + half + g, mid.y, mid.w - half - g, mid.h};
    const int caption_h = static_cast<int>(std::lround(0.14 * mid.h));
    const int swatch_h = static_cast<int>(std::lround(0.12 * mid.h));
    const int side = std::min(right.w, right.h - caption_h - swatch_h - 2 * g);
    char caption[64];
    std::snprintf(caption, sizeof caption, "This is how it will print: %d colour%s",
                  filament_colours, filament_colours == 1 ? "" : "s");
    l.elements.push_back(area("filament_caption", ElementKind::kText,
                              {right.x, right.y, right.w, caption_h}, caption));
    const int panel_x = right.x + (right.w - side) / 2;
    const int panel_y = right.y + caption_h + g;
    l.elements.push_back(
        area("filament_panel", ElementKind::kImage, {panel_x, panel_y, side, side}));
    const int row_w = std::min(right.w, std::max(side, filament_colours * side / 3));
    const int row_x = right.x + (right.w - row_w) / 2;
    const int w = (row_w - (filament_colours - 1) * g) / filament_colours;
    for (int k = 0; k < filament_colours; ++k) {
      l.elements.push_back(area("filament_swatch_" + std::to_string(k), ElementKind::kImage,
                                {row_x + k * (w + g), panel_y + side + g, w, swatch_h}));
    }
  }
  l.elements.push_back(
      button("change", region(c, 0, 0.8, 0.25, 1), "Change", "pencil", UiAction::kChange));
  l.elements.push_back(
      button("print", region(c, 0.75, 0.8, 1, 1), "Print", "printer", UiAction::kPrint));
  add_corners(l, c, false);
  return l;
}

ScreenLayout print_confirm_layout(const ScreenConfig& c) {
  ScreenLayout l;
  l.state = SessionState::kPreview;
  const int t = target_px(c), g = gap_px(c);
  const Rect mid = middle(c);
  // Two big buttons side by side (3:2, at least the minimum target high) under the question.
  const int h = std::max(t, std::min(mid.h / 2, (mid.w - 8 * g) * 2 / 7));
  const int w = std::max(t, h * 3 / 2);
  const int question_h = std::max(t, h / 2);
  const int card_w = 2 * w + 6 * g, card_h = question_h + h + 5 * g;
  const int x0 = mid.x + (mid.w - card_w) / 2;
  const int y0 = mid.y + std::max(0, (mid.h - card_h) / 2);
  l.elements.push_back(area("print_card", ElementKind::kText, {x0, y0, card_w, card_h}));
  l.elements.push_back(area("print_question", ElementKind::kText,
                            {x0 + 2 * g, y0 + 2 * g, card_w - 4 * g, question_h},
                            "Print this one?"));
  const int by = y0 + 3 * g + question_h;
  l.elements.push_back(button("print_no", {x0 + 2 * g, by, w, h}, "Not yet", "exit"));
  l.elements.push_back(
      button("print_yes", {x0 + 4 * g + w, by, w, h}, "Yes, print", "printer", UiAction::kPrint));
  return l;
}

std::vector<std::string> violations(const ScreenLayout& layout, const ScreenConfig& c) {
  std::vector<std::string> out;
  for (const Element& e : layout.elements) {
    if (!e.touch_target() && e.kind != ElementKind::kHoldArea) continue;
    const double w_mm = e.rect.w / c.px_per_mm_x(), h_mm = e.rect.h / c.px_per_mm_y();
    if (w_mm + 1e-9 < c.min_target_mm || h_mm + 1e-9 < c.min_target_mm) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: %.1f x %.1f mm", e.id.c_str(), w_mm, h_mm);
      out.push_back(buf);
    }
  }
  return out;
}

}  // namespace cs::ui
