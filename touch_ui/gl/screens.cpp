#include "touch_ui/gl/screens.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace cs::touch_ui {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// A bright, friendly palette on a warm background.
constexpr Color kBackground = rgb(0xFFF4E0);
constexpr Color kInk = rgb(0x2B2540);
constexpr Color kSoftInk = rgb(0x6B6480);
constexpr Color kWhite = rgb(0xFFFFFF);
constexpr Color kOrange = rgb(0xFF8A1F);
constexpr Color kGreen = rgb(0x27B15E);
constexpr Color kBlue = rgb(0x3B7BFF);
constexpr Color kPurple = rgb(0x8B5CF6);
constexpr Color kRed = rgb(0xF2545B);
constexpr Color kYellow = rgb(0xFFC93C);
constexpr Color kPanel = rgb(0xFFFFFF);
constexpr Color kPartColours[] = {rgb(0xFF5E7E), rgb(0x3B7BFF), rgb(0x27B15E), rgb(0xFF8A1F),
                                  rgb(0x8B5CF6), rgb(0x00B8C4), rgb(0xE0A800)};
Color part_colour(int i) { return kPartColours[static_cast<size_t>(i) % std::size(kPartColours)]; }

const char* tool_word(AnnotateTool t) {
  switch (t) {
    case AnnotateTool::kOutline:
      return "Outline";
    case AnnotateTool::kPlane:
      return "Turn";
    case AnnotateTool::kLandmarks:
      return "Pairs";
    case AnnotateTool::kMidline:
      return "Middle";
  }
  return "";
}
Icon tool_icon(AnnotateTool t) {
  switch (t) {
    case AnnotateTool::kOutline:
      return Icon::kOutline;
    case AnnotateTool::kPlane:
      return Icon::kPlane;
    case AnnotateTool::kLandmarks:
      return Icon::kLandmarks;
    case AnnotateTool::kMidline:
      return Icon::kMidline;
  }
  return Icon::kStar;
}

}  // namespace

ScreenLayout::ScreenLayout(int w, int h, const ScreenMetrics& metrics)
    : width(w), height(h), px_per_mm(metrics.px_per_mm() * static_cast<float>(w) /
                                     static_cast<float>(std::max(1, metrics.width_px))) {
  const float W = static_cast<float>(w), H = static_cast<float>(h);
  const float gap = 0.01f * W;
  top_bar = {0, 0, W, 0.15f * H};
  bottom_bar = {0, 0.8f * H, W, 0.2f * H};
  close = Rect{0, 0, 0.15f * W, 0.15f * H}.inset(gap);
  staff_corner = {0.85f * W, 0, 0.15f * W, 0.15f * H};
  bar_left = Rect{0, 0.8f * H, 0.25f * W, 0.2f * H}.inset(gap);
  bar_centre = Rect{0.375f * W, 0.8f * H, 0.25f * W, 0.2f * H}.inset(gap);
  bar_right = Rect{0.75f * W, 0.8f * H, 0.25f * W, 0.2f * H}.inset(gap);
  viewfinder = {0.15f * W, 0.16f * H, 0.7f * W, 0.62f * H};
  // Annotate: tools on the left, the drawing, the live view and the part list on the right.
  const float band_y = 0.15f * H, band_h = 0.65f * H;
  const float tool_w = 0.13f * W;
  const float tool_h = (band_h - 5 * gap) / kToolCount;
  for (int i = 0; i < kToolCount; ++i) {
    tools[i] = {gap, band_y + gap + static_cast<float>(i) * (tool_h + gap), tool_w, tool_h};
  }
  drawing_area = {tool_w + 2 * gap, band_y + gap, 0.5f * W, band_h - 2 * gap};
  const float right_x = drawing_area.x + drawing_area.w + gap;
  const float right_w = W - right_x - gap;
  live_view = {right_x, band_y + gap, right_w, 0.55f * band_h};
  const float below = live_view.y + live_view.h + gap;
  const float row_h = band_y + band_h - gap - below;
  part_list = {right_x, below, right_w * 0.52f, row_h};
  twin = {part_list.x + part_list.w + gap, below, right_w * 0.48f - gap, row_h / 2 - gap / 2};
  depth_up = {twin.x, below + row_h / 2 + gap / 2, twin.w / 2 - gap / 2, row_h / 2 - gap / 2};
  depth_down = {depth_up.x + depth_up.w + gap, depth_up.y, depth_up.w, depth_up.h};
  add_part = {part_list.x, part_list.y + part_list.h - 0.32f * row_h, part_list.w, 0.32f * row_h};
  undo = {0.25f * W + gap, 0.8f * H + gap, 0.11f * W, 0.2f * H - 2 * gap};
  slider = {undo.x + undo.w + 2 * gap, 0.8f * H + gap, 0.75f * W - (undo.x + undo.w + 3 * gap),
            0.2f * H - 2 * gap};
  turntable = {0.2f * W, 0.15f * H, 0.6f * W, 0.65f * H};
  // PIN pad: a 3 x 4 grid in the middle.
  const float key = std::min(0.14f * H, 0.1f * W);
  const float pad_x = W / 2 - 1.5f * key - gap, pad_y = 0.3f * H;
  for (int i = 0; i < 12; ++i) {
    pin_keys[i] = {pad_x + static_cast<float>(i % 3) * (key + gap),
                   pad_y + static_cast<float>(i / 3) * (key + gap), key, key};
  }
  pin_display = {pad_x, pad_y - key * 0.9f - gap, 3 * key + 2 * gap, key * 0.8f};
  pin_close = close;
  staff_exit = bar_centre;
}

Rect ScreenLayout::staff_row(int i) const {
  const float H = static_cast<float>(height), W = static_cast<float>(width);
  const float row_h = 0.1f * H;
  return {0.04f * W, 0.17f * H + static_cast<float>(i) * (row_h + 0.006f * H), 0.92f * W, row_h};
}

Rect ScreenLayout::staff_button(int row, int which) const {
  const Rect r = staff_row(row);
  const float bw = 0.12f * static_cast<float>(width);
  const float x = r.x + r.w - static_cast<float>(3 - which) * (bw + 0.006f * static_cast<float>(width));
  return {x, r.y + 0.06f * r.h, bw, 0.88f * r.h};
}

Rect ScreenLayout::drawing_rect(int iw, int ih) const {
  if (iw <= 0 || ih <= 0) return drawing_area;
  const float s = std::min(drawing_area.w / static_cast<float>(iw),
                           drawing_area.h / static_cast<float>(ih));
  const float w = s * static_cast<float>(iw), h = s * static_cast<float>(ih);
  return {drawing_area.x + (drawing_area.w - w) / 2, drawing_area.y + (drawing_area.h - h) / 2, w,
          h};
}

render::Expected<std::unique_ptr<Screens>> Screens::create(const ScreenMetrics& metrics,
                                                           const std::string& font_path) {
  std::unique_ptr<Screens> s(new Screens);
  s->metrics_ = metrics;
  auto painter = Painter::create();
  if (!painter) return render::Unexpected{painter.error()};
  s->painter_ = std::move(*painter);
  auto text = GlyphAtlas::create(font_path);
  if (!text) return render::Unexpected{text.error()};
  s->text_ = std::move(*text);
  auto live = MeshView::create();
  if (!live) return render::Unexpected{live.error()};
  s->live_ = std::move(*live);
  auto preview = MeshView::create();
  if (!preview) return render::Unexpected{preview.error()};
  s->preview_ = std::move(*preview);
  return s;
}

void Screens::upload(Image& slot, const cv::Mat& image) {
  slot.texture.reset();
  slot.size = {};
  if (image.empty()) return;
  auto texture = render::upload_texture(image, {true, false, GL_CLAMP_TO_EDGE});
  if (!texture) return;  // drawn as an empty frame; the image was unusable
  slot.texture = std::move(*texture);
  slot.size = image.size();
}

void Screens::set_drawing(const cv::Mat& image) {
  upload(drawing_, image);
  drawing_size_ = drawing_.size;
}
void Screens::set_viewfinder(const cv::Mat& image) {
  if (drawing_.texture && viewfinder_.texture && viewfinder_.size == image.size() &&
      image.type() == CV_8UC3) {
    // Same size: update in place (a frame per camera tick).
    cv::Mat rgba, flipped;
    cv::cvtColor(image, rgba, cv::COLOR_BGR2RGBA);
    cv::flip(rgba, flipped, 0);
    glBindTexture(GL_TEXTURE_2D, viewfinder_.texture->get());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.cols, image.rows, GL_RGBA, GL_UNSIGNED_BYTE,
                    flipped.data);
    return;
  }
  upload(viewfinder_, image);
}
void Screens::set_ticket_images(const cv::Mat& qr, const cv::Mat& thumbnail) {
  // The QR code must stay crisp: scale it up with nearest neighbour before uploading.
  if (!qr.empty()) {
    cv::Mat big;
    const int scale = std::max(1, 512 / std::max(1, qr.cols));
    cv::resize(qr, big, {}, scale, scale, cv::INTER_NEAREST);
    upload(qr_, big);
  } else {
    upload(qr_, qr);
  }
  upload(thumbnail_, thumbnail);
}

void Screens::button(const Rect& r, Icon icon, const std::string& word, Color fill, Color ink,
                     bool big) {
  Painter& p = *painter_;
  const float radius = std::min(r.w, r.h) * 0.22f;
  p.rounded_rect({r.x, r.y + 6, r.w, r.h}, radius, rgb(0x000000, 40));  // soft drop shadow
  p.rounded_rect(r, radius, fill);
  const float text_px = metrics_.mm(big ? 8.0 : 6.0);
  const float icon_size = std::min(r.h * 0.55f, metrics_.mm(big ? 16.0 : 12.0));
  if (word.empty()) {
    draw_icon(p, icon, r.centre(), icon_size, ink);
    return;
  }
  if (r.w > r.h * 1.6f) {  // wide: icon left of the word
    const float word_w = text_->measure(word, text_px);
    const float total = icon_size + 0.4f * icon_size + word_w;
    const float x0 = r.x + (r.w - total) / 2;
    draw_icon(p, icon, {x0 + icon_size / 2, r.centre().y}, icon_size, ink);
    text_->draw(p, word, {x0 + icon_size * 1.4f, r.centre().y}, text_px, ink, HAlign::kLeft,
                VAlign::kMiddle);
  } else {  // tall: icon above the word
    draw_icon(p, icon, {r.centre().x, r.y + r.h * 0.4f}, std::min(icon_size, r.h * 0.45f), ink);
    text_->draw(p, word, {r.centre().x, r.y + r.h * 0.82f}, text_px * 0.9f, ink, HAlign::kCentre,
                VAlign::kMiddle);
  }
}

void Screens::title(const ScreenLayout& l, const std::string& text) {
  text_->draw(*painter_, text, {l.width / 2.0f, l.top_bar.h * 0.5f}, metrics_.mm(11), kInk,
              HAlign::kCentre, VAlign::kMiddle);
}

void Screens::draw_message(const ScreenLayout& l, const std::string& message) {
  if (message.empty()) return;
  Painter& p = *painter_;
  const float px = metrics_.mm(6.5);
  const float w = std::min(0.8f * l.width, text_->measure(message, px) + metrics_.mm(14));
  const Rect r{(l.width - w) / 2, l.top_bar.h * 0.9f, w, metrics_.mm(13)};
  p.rounded_rect(r, r.h / 2, kYellow);
  text_->draw(p, message, r.centre(), px, kInk, HAlign::kCentre, VAlign::kMiddle);
}

// A round, bobbing creature for the attract loop: body, ears, eyes that blink, feet.
void Screens::draw_creature(Vec2 c, float size, float t) {
  Painter& p = *painter_;
  const float bob = std::sin(t * 2.2f) * size * 0.05f;
  const float squash = 1.0f + 0.03f * std::sin(t * 4.4f);
  c.y += bob;
  p.ellipse({c.x, c.y + size * 0.62f - bob}, size * 0.45f * (1.0f - bob / size), size * 0.07f, 0,
            rgb(0x000000, 35));
  p.ellipse({c.x - size * 0.25f, c.y + size * 0.48f}, size * 0.14f, size * 0.09f, 0, kOrange);
  p.ellipse({c.x + size * 0.25f, c.y + size * 0.48f}, size * 0.14f, size * 0.09f, 0, kOrange);
  p.ellipse({c.x - size * 0.3f, c.y - size * 0.42f}, size * 0.12f, size * 0.22f, -0.35f,
            rgb(0x7C4DDB));
  p.ellipse({c.x + size * 0.3f, c.y - size * 0.42f}, size * 0.12f, size * 0.22f, 0.35f,
            rgb(0x7C4DDB));
  p.ellipse(c, size * 0.5f * squash, size * 0.45f / squash, 0, kPurple);
  p.ellipse({c.x, c.y + size * 0.12f}, size * 0.3f, size * 0.25f, 0, rgb(0xC4B2FF));
  const bool blink = std::fmod(t, 3.7f) < 0.15f;
  for (float side : {-1.0f, 1.0f}) {
    const Vec2 eye{c.x + side * size * 0.17f, c.y - size * 0.1f};
    if (blink) {
      p.line({eye.x - size * 0.07f, eye.y}, {eye.x + size * 0.07f, eye.y}, size * 0.03f, kInk);
    } else {
      p.circle(eye, size * 0.09f, kWhite);
      p.circle({eye.x + size * 0.02f * std::sin(t), eye.y + size * 0.01f}, size * 0.045f, kInk);
    }
  }
  p.polyline({{c.x - size * 0.1f, c.y + size * 0.06f}, {c.x, c.y + size * 0.12f},
              {c.x + size * 0.1f, c.y + size * 0.06f}},
             size * 0.025f, kInk);
}

void Screens::draw_attract(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  const float t = static_cast<float>(m.time_s);
  // Floating confetti dots.
  for (int i = 0; i < 18; ++i) {
    const float fx = std::fmod(0.13f + 0.618f * static_cast<float>(i), 1.0f);
    const float fy = std::fmod(0.31f + 0.414f * static_cast<float>(i) + 0.03f * t, 1.0f);
    p.circle({fx * static_cast<float>(l.width), (1.0f - fy) * static_cast<float>(l.height)},
             l.px_per_mm * (3.0f + static_cast<float>(i % 4)), part_colour(i).with_alpha(110));
  }
  text_->draw(p, "Make your drawing come alive!", {l.width / 2.0f, 0.16f * l.height},
              metrics_.mm(12), kInk, HAlign::kCentre, VAlign::kMiddle);
  draw_creature({l.width / 2.0f, 0.5f * l.height}, 0.36f * l.height, t);
  // A pulsing "touch" prompt.
  const float pulse = 0.5f + 0.5f * std::sin(t * 3.0f);
  const Rect prompt{0.3f * l.width, 0.8f * l.height, 0.4f * l.width, 0.13f * l.height};
  p.rounded_rect(prompt.inset(-pulse * l.px_per_mm * 2), prompt.h / 2, kOrange.with_alpha(90));
  p.rounded_rect(prompt, prompt.h / 2, kOrange);
  draw_icon(p, Icon::kStar, {prompt.x + prompt.h * 0.7f, prompt.centre().y}, prompt.h * 0.5f,
            kWhite);
  text_->draw(p, "Touch to start", {prompt.centre().x + prompt.h * 0.25f, prompt.centre().y},
              metrics_.mm(10), kWhite, HAlign::kCentre, VAlign::kMiddle);
}

void Screens::draw_capture(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  title(l, "Hold up your drawing");
  const Rect vf = l.viewfinder;
  p.rounded_rect(vf, l.px_per_mm * 4, rgb(0x2B2540));
  if (viewfinder_.texture) {
    const float s = std::min(vf.w / static_cast<float>(viewfinder_.size.width),
                             vf.h / static_cast<float>(viewfinder_.size.height));
    const float w = s * static_cast<float>(viewfinder_.size.width);
    const float h = s * static_cast<float>(viewfinder_.size.height);
    p.image(viewfinder_.texture->get(), {vf.x + (vf.w - w) / 2, vf.y + (vf.h - h) / 2, w, h});
  } else {
    text_->draw(p, "Starting the camera...", vf.centre(), metrics_.mm(7), kWhite,
                HAlign::kCentre, VAlign::kMiddle);
  }
  // The frame guide: corner brackets where the sheet should go (A4 landscape-ish).
  const Rect guide = vf.inset(std::min(vf.w, vf.h) * 0.1f);
  const float arm = guide.h * 0.18f, th = l.px_per_mm * 2.2f;
  const Color g = kYellow;
  const Vec2 corners[4] = {{guide.x, guide.y},
                           {guide.x + guide.w, guide.y},
                           {guide.x + guide.w, guide.y + guide.h},
                           {guide.x, guide.y + guide.h}};
  for (int i = 0; i < 4; ++i) {
    const float sx = (i == 1 || i == 2) ? -1.0f : 1.0f, sy = (i >= 2) ? -1.0f : 1.0f;
    p.line(corners[i], {corners[i].x + sx * arm, corners[i].y}, th, g);
    p.line(corners[i], {corners[i].x, corners[i].y + sy * arm}, th, g);
  }
  const std::string& guidance = m.message.empty() ? m.guidance : m.message;
  const float gpx = metrics_.mm(6.5);
  const float gw = text_->measure(guidance, gpx) + metrics_.mm(12);
  const Rect band{vf.centre().x - gw / 2, vf.y + vf.h - metrics_.mm(16), gw, metrics_.mm(12)};
  p.rounded_rect(band, band.h / 2, rgb(0x000000, 150));
  text_->draw(p, guidance, band.centre(), gpx, kWhite, HAlign::kCentre, VAlign::kMiddle);
  button(l.close, Icon::kClose, "Stop", kRed, kWhite);
  // The shutter: a big round button in the bar's centre.
  const Vec2 sc = l.bar_centre.centre();
  const float r = std::min(l.bar_centre.h, l.bar_centre.w) * 0.48f;
  p.circle({sc.x, sc.y + 5}, r, rgb(0x000000, 40));
  p.circle(sc, r, kWhite);
  p.circle(sc, r * 0.82f, kOrange);
  draw_icon(p, Icon::kCamera, {sc.x, sc.y - r * 0.12f}, r * 0.8f, kWhite);
  text_->draw(p, "Snap!", {sc.x, sc.y + r * 0.5f}, metrics_.mm(5), kWhite, HAlign::kCentre,
              VAlign::kMiddle);
}

void Screens::draw_annotate(const ScreenLayout& l, const FrameModel& m, bool flip_y) {
  Painter& p = *painter_;
  const AnnotateView& a = m.annotate;
  title(l, a.hint.empty() ? "Show us the parts" : a.hint);
  button(l.close, Icon::kClose, "Stop", kRed, kWhite);
  for (int i = 0; i < kToolCount; ++i) {
    const auto tool = static_cast<AnnotateTool>(i);
    const bool on = tool == a.tool;
    button(l.tools[i], tool_icon(tool), tool_word(tool), on ? kBlue : kPanel, on ? kWhite : kInk);
  }
  // The drawing with every part's annotations.
  const Rect da = l.drawing_area;
  p.rounded_rect(da, l.px_per_mm * 3, kPanel);
  const int iw = drawing_size_.width > 0 ? drawing_size_.width : a.annotations.width;
  const int ih = drawing_size_.height > 0 ? drawing_size_.height : a.annotations.height;
  const Rect dr = l.drawing_rect(iw, ih);
  if (drawing_.texture) p.image(drawing_.texture->get(), dr);
  const float s = iw > 0 ? dr.w / static_cast<float>(iw) : 1.0f;
  auto to_screen = [&](const Point2& q) {
    return Vec2{dr.x + s * static_cast<float>(q.x()), dr.y + s * static_cast<float>(q.y())};
  };
  const float stroke_w = l.px_per_mm * 1.1f;
  for (size_t i = 0; i < a.annotations.parts.size(); ++i) {
    const PartAnnotation& part = a.annotations.parts[i];
    const bool selected = static_cast<int>(i) == a.selected_part;
    const Color c = part_colour(static_cast<int>(i));
    std::vector<Vec2> outline;
    for (const Point2& q : part.outline) outline.push_back(to_screen(q));
    if (selected) p.polyline(outline, stroke_w * 2.4f, kWhite.with_alpha(200), true);
    p.polyline(outline, selected ? stroke_w * 1.4f : stroke_w, c, true);
    // The symmetry plane: the drag line from the centroid and the rotated circle it implies.
    if (part.symmetry.kind == SymmetryAnnotation::Kind::kExplicit && !part.outline.empty()) {
      Point2 centroid = Point2::Zero();
      for (const Point2& q : part.outline) centroid += q;
      centroid /= static_cast<double>(part.outline.size());
      const Vec2 cc = to_screen(centroid);
      Point2 d = part.symmetry.direction.normalized();
      const float angle = static_cast<float>(part.symmetry.angle_deg) * kPi / 180.0f;
      float radius = 0;
      for (const Point2& q : part.outline) {
        radius = std::max(radius, static_cast<float>((q - centroid).norm()));
      }
      radius *= 0.45f * s;
      // A circle in the symmetry plane seen from the viewer: full size along the rotation
      // axis (perpendicular to d), cos(angle) along d.
      const float rot = std::atan2(static_cast<float>(d.y()), static_cast<float>(d.x()));
      p.ellipse(cc, std::max(1.0f, radius * std::cos(angle)), radius, rot, c.with_alpha(70));
      const Vec2 tip{cc.x + static_cast<float>(d.x()) * radius * std::sin(angle) * 1.3f,
                     cc.y + static_cast<float>(d.y()) * radius * std::sin(angle) * 1.3f};
      p.line(cc, tip, stroke_w * 1.2f, c);
      p.circle(tip, stroke_w * 2.2f, c);
    }
    for (const LandmarkPair& pair : part.landmarks) {
      const Vec2 f = to_screen(pair.first), g = to_screen(pair.second);
      p.line(f, g, stroke_w * 0.6f, c.with_alpha(160));
      p.circle(f, stroke_w * 2.6f, kWhite);
      p.circle(f, stroke_w * 1.9f, c);
      p.circle(g, stroke_w * 2.6f, kWhite);
      p.circle(g, stroke_w * 1.9f, c);
    }
    if (part.midline.size() >= 2) {
      std::vector<Vec2> mid;
      for (const Point2& q : part.midline) mid.push_back(to_screen(q));
      p.polyline(mid, stroke_w, c.with_alpha(220));
      for (size_t k = 0; k < mid.size(); ++k) {
        const bool dragged = selected && static_cast<int>(k) == a.dragged_midline_point;
        p.circle(mid[k], stroke_w * (dragged ? 3.2f : 2.0f), kWhite);
        p.ring(mid[k], stroke_w * (dragged ? 3.2f : 2.0f), stroke_w * 0.8f, c);
      }
    }
  }
  if (a.stroke.size() >= 2) {
    std::vector<Vec2> trace;
    for (const Point2& q : a.stroke) trace.push_back(to_screen(q));
    p.polyline(trace, stroke_w * 1.5f, kOrange);
  }
  if (a.pending_landmark) {
    p.ring(to_screen(*a.pending_landmark), stroke_w * 3.5f, stroke_w, kOrange);
    p.circle(to_screen(*a.pending_landmark), stroke_w * 1.6f, kOrange);
  }
  if (a.plane_drag_from && a.plane_drag_to) {
    p.line(to_screen(*a.plane_drag_from), to_screen(*a.plane_drag_to), stroke_w * 1.4f, kOrange);
  }
  // The live 3D view of the selected part.
  p.rounded_rect(l.live_view, l.px_per_mm * 3, rgb(0xE9F1FF));
  text_->draw(p, "Your creature in 3D", {l.live_view.x + l.px_per_mm * 4, l.live_view.y + l.px_per_mm * 4},
              metrics_.mm(4.5), kSoftInk, HAlign::kLeft, VAlign::kTop);
  if (live_->empty()) {
    text_->draw(p, "Trace a part to see it here", l.live_view.centre(), metrics_.mm(5), kSoftInk,
                HAlign::kCentre, VAlign::kMiddle);
  }
  p.flush();
  live_->draw(l.live_view.inset(l.px_per_mm * 6), l.width, l.height, flip_y,
              0.5f * std::sin(static_cast<float>(m.time_s) * 0.8f), 0.15f,
              part_colour(std::max(0, a.selected_part)));
  // Part list: chips with the part names.
  p.rounded_rect(l.part_list, l.px_per_mm * 3, kPanel);
  const float chip_h = metrics_.mm(9);
  float y = l.part_list.y + l.px_per_mm * 2;
  const size_t shown = std::min<size_t>(a.annotations.parts.size(), 3);
  const size_t first = a.annotations.parts.size() > shown ? a.annotations.parts.size() - shown : 0;
  for (size_t i = first; i < a.annotations.parts.size(); ++i) {
    const bool selected = static_cast<int>(i) == a.selected_part;
    const Rect chip{l.part_list.x + l.px_per_mm * 2, y, l.part_list.w - l.px_per_mm * 4, chip_h};
    p.rounded_rect(chip, chip_h / 2, selected ? part_colour(static_cast<int>(i)) : rgb(0xF1EDE6));
    std::string name = a.annotations.parts[i].name;
    if (a.annotations.parts[i].mirror_of) name += " (twin)";
    text_->draw(p, name, {chip.x + chip_h * 0.5f, chip.centre().y}, metrics_.mm(4.5),
                selected ? kWhite : kInk, HAlign::kLeft, VAlign::kMiddle);
    y += chip_h + l.px_per_mm;
  }
  button(l.add_part, Icon::kPencil, "New part", kYellow, kInk);
  button(l.twin, Icon::kTwin, "Twin", kPurple, kWhite);
  button(l.depth_up, Icon::kDepth, "Front", kPanel, kInk);
  button(l.depth_down, Icon::kDepth, "Back", kPanel, kInk);
  // Bottom bar: retake, undo, thickness slider, make it.
  button(l.bar_left, Icon::kCamera, "Retake", kPanel, kInk, true);
  button(l.undo, Icon::kUndo, "Undo", a.can_undo ? kOrange : rgb(0xE5DED3),
         a.can_undo ? kWhite : kSoftInk);
  const Rect sl = l.slider;
  p.rounded_rect(sl, l.px_per_mm * 3, kPanel);
  text_->draw(p, "Thin", {sl.x + l.px_per_mm * 4, sl.centre().y}, metrics_.mm(5), kSoftInk,
              HAlign::kLeft, VAlign::kMiddle);
  text_->draw(p, "Fat", {sl.x + sl.w - l.px_per_mm * 4, sl.centre().y}, metrics_.mm(5), kSoftInk,
              HAlign::kRight, VAlign::kMiddle);
  const float track_x0 = sl.x + metrics_.mm(20), track_x1 = sl.x + sl.w - metrics_.mm(18);
  p.line({track_x0, sl.centre().y}, {track_x1, sl.centre().y}, l.px_per_mm * 2.5f, rgb(0xE5DED3));
  double thickness = 1.0;
  if (a.selected_part >= 0 && a.selected_part < static_cast<int>(a.annotations.parts.size())) {
    thickness = a.annotations.parts[static_cast<size_t>(a.selected_part)].thickness;
  }
  // The slider covers thickness 0.25 .. 2 (annotations.md's range is checked by the editor).
  const float f = static_cast<float>(std::clamp((thickness - 0.25) / 1.75, 0.0, 1.0));
  const float knob_x = track_x0 + f * (track_x1 - track_x0);
  p.line({track_x0, sl.centre().y}, {knob_x, sl.centre().y}, l.px_per_mm * 2.5f, kBlue);
  p.circle({knob_x, sl.centre().y + 4}, metrics_.mm(7.5), rgb(0x000000, 40));
  p.circle({knob_x, sl.centre().y}, metrics_.mm(7.5), kBlue);
  p.circle({knob_x, sl.centre().y}, metrics_.mm(3), kWhite);
  button(l.bar_right, Icon::kCheck, "Make it!", kGreen, kWhite, true);
}

void Screens::draw_build(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  title(l, "Making your creature...");
  const float t = static_cast<float>(m.time_s);
  draw_creature({l.width / 2.0f, 0.5f * l.height}, 0.28f * l.height, t * 1.5f);
  // Spinning dots.
  const Vec2 c{l.width / 2.0f, 0.86f * l.height};
  for (int i = 0; i < 8; ++i) {
    const float a = t * 3.0f + static_cast<float>(i) * kPi / 4;
    p.circle({c.x + std::cos(a) * metrics_.mm(8), c.y + std::sin(a) * metrics_.mm(8)},
             metrics_.mm(1.2 + 0.25 * i), part_colour(i));
  }
}

void Screens::draw_preview(const ScreenLayout& l, const FrameModel& m, bool flip_y) {
  Painter& p = *painter_;
  title(l, "Here it is! Swipe to spin it");
  const Rect tt = l.turntable;
  p.ellipse({tt.centre().x, tt.y + tt.h * 0.93f}, tt.w * 0.3f, tt.h * 0.05f, 0, rgb(0x000000, 30));
  if (preview_->empty()) {
    text_->draw(p, "Your creature is ready", tt.centre(), metrics_.mm(8), kSoftInk,
                HAlign::kCentre, VAlign::kMiddle);
  }
  draw_icon(p, Icon::kArrowLeft, {tt.x - metrics_.mm(12), tt.centre().y}, metrics_.mm(14),
            kOrange.with_alpha(150));
  draw_icon(p, Icon::kArrowRight, {tt.x + tt.w + metrics_.mm(12), tt.centre().y}, metrics_.mm(14),
            kOrange.with_alpha(150));
  p.flush();
  preview_->draw(tt, l.width, l.height, flip_y, m.turntable_yaw, 0.2f, rgb(0xC4B2FF));
  button(l.bar_left, Icon::kPencil, "Change", kPanel, kInk, true);
  button(l.bar_right, Icon::kPrint, "Print it!", kGreen, kWhite, true);
}

void Screens::draw_print(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  title(l, "Sending it to the printer");
  draw_icon(p, Icon::kPrint, {l.width / 2.0f, 0.42f * l.height}, 0.3f * l.height, kBlue);
  const Rect bar{0.25f * l.width, 0.68f * l.height, 0.5f * l.width, metrics_.mm(9)};
  p.rounded_rect(bar, bar.h / 2, rgb(0xE5DED3));
  // Indeterminate progress: a band sweeping along the bar.
  const float f = static_cast<float>(std::fmod(m.time_s * 0.5, 1.0));
  const float bw = bar.w * 0.3f;
  const float x = bar.x + f * (bar.w - bw);
  p.rounded_rect({x, bar.y, bw, bar.h}, bar.h / 2, kBlue);
  draw_message(l, m.message);
}

void Screens::draw_ticket(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  title(l, "Done! Show this code at the counter");
  const Rect card{0.08f * l.width, 0.17f * l.height, 0.84f * l.width, 0.6f * l.height};
  p.rounded_rect({card.x, card.y + 8, card.w, card.h}, l.px_per_mm * 5, rgb(0x000000, 30));
  p.rounded_rect(card, l.px_per_mm * 5, kPanel);
  const float side = card.h * 0.8f;
  const Rect thumb{card.x + card.h * 0.1f, card.y + card.h * 0.1f, side, side};
  if (thumbnail_.texture) {
    const float s = std::min(side / static_cast<float>(thumbnail_.size.width),
                             side / static_cast<float>(thumbnail_.size.height));
    const float w = s * static_cast<float>(thumbnail_.size.width);
    const float h = s * static_cast<float>(thumbnail_.size.height);
    p.image(thumbnail_.texture->get(), {thumb.x + (side - w) / 2, thumb.y + (side - h) / 2, w, h});
  } else {
    draw_creature(thumb.centre(), side * 0.8f, 0);
  }
  const Rect qr{card.x + card.w - side - card.h * 0.1f, thumb.y, side, side};
  if (qr_.texture) p.image(qr_.texture->get(), qr);
  const float mid_x = (thumb.x + thumb.w + qr.x) / 2;
  text_->draw(p, "Your code", {mid_x, card.y + card.h * 0.22f}, metrics_.mm(7), kSoftInk,
              HAlign::kCentre, VAlign::kMiddle);
  text_->draw(p, m.claim_code.empty() ? "---" : m.claim_code, {mid_x, card.y + card.h * 0.45f},
              metrics_.mm(22), kInk, HAlign::kCentre, VAlign::kMiddle);
  if (!m.ready_time.empty()) {
    text_->draw(p, "Ready at " + m.ready_time, {mid_x, card.y + card.h * 0.72f}, metrics_.mm(9),
                kOrange, HAlign::kCentre, VAlign::kMiddle);
  }
  draw_message(l, m.message);
  button(l.bar_centre, Icon::kCheck, "Done", kGreen, kWhite, true);
}

void Screens::draw_staff(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  text_->draw(p, "Staff: print jobs", {l.width / 2.0f, l.top_bar.h * 0.5f}, metrics_.mm(8), kInk,
              HAlign::kCentre, VAlign::kMiddle);
  const int rows = std::min<int>(l.staff_rows(), static_cast<int>(m.staff_jobs.size()));
  if (rows == 0) {
    text_->draw(p, "No jobs", {l.width / 2.0f, 0.4f * l.height}, metrics_.mm(8), kSoftInk,
                HAlign::kCentre, VAlign::kMiddle);
  }
  static const char* kWords[3] = {"Cancel", "Reprint", "Approve"};
  static const Color kFills[3] = {kRed, kBlue, kGreen};
  for (int i = 0; i < rows; ++i) {
    const Rect row = l.staff_row(i);
    p.rounded_rect(row, l.px_per_mm * 2, i % 2 ? rgb(0xFBF7F0) : kPanel);
    text_->draw(p, m.staff_jobs[static_cast<size_t>(i)], {row.x + l.px_per_mm * 4, row.centre().y},
                metrics_.mm(5), kInk, HAlign::kLeft, VAlign::kMiddle);
    for (int b = 0; b < 3; ++b) {
      const Rect r = l.staff_button(i, b);
      p.rounded_rect(r, r.h * 0.2f, kFills[b]);
      text_->draw(p, kWords[b], r.centre(), metrics_.mm(4.8), kWhite, HAlign::kCentre,
                  VAlign::kMiddle);
    }
  }
  draw_message(l, m.message);
  button(l.staff_exit, Icon::kArrowLeft, "Exit", kInk, kWhite, true);
}

void Screens::draw_pin_pad(const ScreenLayout& l, const FrameModel& m) {
  Painter& p = *painter_;
  p.rect({0, 0, static_cast<float>(l.width), static_cast<float>(l.height)}, rgb(0x1E1A2E, 215));
  text_->draw(p, "Staff PIN", {l.width / 2.0f, l.top_bar.h * 0.5f}, metrics_.mm(8), kWhite,
              HAlign::kCentre, VAlign::kMiddle);
  p.rounded_rect(l.pin_display, l.pin_display.h * 0.25f, kPanel);
  std::string dots;
  for (size_t i = 0; i < m.pin_digits.size(); ++i) dots += "\u25CF";
  text_->draw(p, dots, l.pin_display.centre(), metrics_.mm(8), kInk, HAlign::kCentre,
              VAlign::kMiddle);
  static const char* kLabels[12] = {"1", "2", "3", "4", "5", "6", "7", "8", "9", "", "0", "OK"};
  for (int i = 0; i < 12; ++i) {
    const Rect& k = l.pin_keys[i];
    const bool ok = i == 11;
    p.rounded_rect(k, k.h * 0.2f, ok ? kGreen : kPanel);
    if (i == 9) {
      draw_icon(p, Icon::kBack, k.centre(), k.h * 0.45f, kInk);
    } else {
      text_->draw(p, kLabels[i], k.centre(), metrics_.mm(ok ? 7 : 9), ok ? kWhite : kInk,
                  HAlign::kCentre, VAlign::kMiddle);
    }
  }
  button(l.pin_close, Icon::kClose, "Close", kRed, kWhite);
}

void Screens::draw_countdown(const ScreenLayout& l, int seconds) {
  Painter& p = *painter_;
  p.rect({0, 0, static_cast<float>(l.width), static_cast<float>(l.height)}, rgb(0x1E1A2E, 150));
  const Rect card{0.3f * l.width, 0.25f * l.height, 0.4f * l.width, 0.5f * l.height};
  p.rounded_rect(card, l.px_per_mm * 6, kPanel);
  text_->draw(p, "Still there?", {card.centre().x, card.y + card.h * 0.18f}, metrics_.mm(10), kInk,
              HAlign::kCentre, VAlign::kMiddle);
  const Vec2 c{card.centre().x, card.y + card.h * 0.52f};
  p.circle(c, card.h * 0.22f, kOrange);
  text_->draw(p, std::to_string(std::max(0, seconds)), c, metrics_.mm(16), kWhite,
              HAlign::kCentre, VAlign::kMiddle);
  text_->draw(p, "Touch the screen to keep going", {card.centre().x, card.y + card.h * 0.86f},
              metrics_.mm(5.5), kSoftInk, HAlign::kCentre, VAlign::kMiddle);
}

void Screens::draw(const FrameModel& m, int width, int height, bool flip_y) {
  Painter& p = *painter_;
  const ScreenLayout l(width, height, metrics_);
  p.begin_frame(width, height, flip_y);
  p.clear(kBackground);
  switch (m.state) {
    case kiosk::SessionState::kAttract:
      draw_attract(l, m);
      break;
    case kiosk::SessionState::kCapture:
      draw_capture(l, m);
      break;
    case kiosk::SessionState::kAnnotate:
      draw_annotate(l, m, flip_y);
      draw_message(l, m.message);
      break;
    case kiosk::SessionState::kBuild:
      draw_build(l, m);
      break;
    case kiosk::SessionState::kPreview:
      draw_preview(l, m, flip_y);
      draw_message(l, m.message);
      break;
    case kiosk::SessionState::kPrint:
      draw_print(l, m);
      break;
    case kiosk::SessionState::kTicket:
      draw_ticket(l, m);
      break;
    case kiosk::SessionState::kStaff:
      draw_staff(l, m);
      break;
  }
  if (m.pin_pad) draw_pin_pad(l, m);
  if (m.idle_seconds_left) draw_countdown(l, *m.idle_seconds_left);
  p.flush();
}

}  // namespace cs::touch_ui
