// The session screens (attract, capture, annotate, build, preview), their shared elements and
// Screens' setup; the panels and overlays are in screens_panels.cpp.
#include "touch_ui/gl/screens.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "touch_ui/gl/internal/screens_style.h"

namespace cs::touch_ui {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

}  // namespace

Rect to_rect(const ui::Rect& r) {
  return {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.w),
          static_cast<float>(r.h)};
}

ui::ScreenLayout layout_for(kiosk::SessionState state, const ui::ScreenConfig& config) {
  return ui::screen_layout(state, config);
}

render::Expected<std::unique_ptr<Screens>> Screens::create(const ui::ScreenConfig& config,
                                                           const std::string& font_path) {
  std::unique_ptr<Screens> s(new Screens);
  s->config_ = config;
  s->metrics_ = {config.width_px, config.height_px, config.width_mm, config.height_mm};
  auto painter = Painter::create();
  if (!painter) return Unexpected(painter.error());
  s->painter_ = std::move(*painter);
  auto text = GlyphAtlas::create(font_path);
  if (!text) return Unexpected(text.error());
  s->text_ = std::move(*text);
  auto live = MeshView::create();
  if (!live) return Unexpected(live.error());
  s->live_ = std::move(*live);
  auto preview = MeshView::create();
  if (!preview) return Unexpected(preview.error());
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
  if (viewfinder_.texture && viewfinder_.size == image.size() && image.type() == CV_8UC3) {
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

void Screens::set_filament_preview(const cv::Mat& panel, Color background) {
  upload(filament_, panel);
  filament_background_ = background;
}

void Screens::set_staff_previews(const std::vector<cv::Mat>& panels) {
  staff_previews_.resize(panels.size());
  for (size_t i = 0; i < panels.size(); ++i) upload(staff_previews_[i], panels[i]);
}

void Screens::set_ticket_images(const cv::Mat& qr, const cv::Mat& thumbnail) {
  // The QR code must stay crisp: scale it up with nearest neighbour before uploading.
  cv::Mat big;
  if (!qr.empty()) {
    const int scale = std::max(1, 512 / std::max(1, qr.cols));
    cv::resize(qr, big, {}, scale, scale, cv::INTER_NEAREST);
  }
  upload(qr_, big);
  upload(thumbnail_, thumbnail);
}

void Screens::text_in(const Rect& r, const std::string& text, float size_mm, Color ink) {
  float px = mm(size_mm);
  const float width = text_->measure(text, px);
  if (width > r.w * 0.95f && width > 0) px *= r.w * 0.95f / width;  // shrink to fit
  text_->draw(*painter_, text, r.centre(), px, ink, HAlign::kCentre, VAlign::kMiddle);
}

void Screens::button(const Rect& r, const std::string& icon_name, const std::string& word,
                     Color fill, Color ink) {
  Painter& p = *painter_;
  const float radius = std::min(r.w, r.h) * 0.22f;
  p.rounded_rect({r.x, r.y + mm(1.0), r.w, r.h}, radius, rgb(0x000000, 40));  // soft shadow
  p.rounded_rect(r, radius, fill);
  const Icon icon = icon_named(icon_name);
  const bool big = r.h > mm(25);
  float text_px = mm(big ? 8.0 : 5.5);
  if (icon == Icon::kNone) {
    text_in(r, word, big ? 8.0f : (word.size() <= 2 ? 10.0f : 5.5f), ink);
    return;
  }
  if (word.empty()) {
    draw_icon(p, icon, r.centre(), std::min(r.w, r.h) * 0.6f, ink);
    return;
  }
  if (r.w > r.h * 1.5f) {  // wide: icon left of the word
    const float icon_size = std::min(r.h * 0.55f, mm(big ? 16.0 : 10.0));
    float word_w = text_->measure(word, text_px);
    const float room = r.w - icon_size * 1.6f - mm(4);
    if (word_w > room && word_w > 0) {
      text_px *= room / word_w;
      word_w = room;
    }
    const float total = icon_size * 1.4f + word_w;
    const float x0 = r.x + (r.w - total) / 2;
    draw_icon(p, icon, {x0 + icon_size / 2, r.centre().y}, icon_size, ink);
    text_->draw(p, word, {x0 + icon_size * 1.4f, r.centre().y}, text_px, ink, HAlign::kLeft,
                VAlign::kMiddle);
  } else {  // square: icon above the word
    const float icon_size = r.h * 0.42f;
    draw_icon(p, icon, {r.centre().x, r.y + r.h * 0.38f}, icon_size, ink);
    float px = std::min(mm(4.5), r.h * 0.2f);
    const float w = text_->measure(word, px);
    if (w > r.w * 0.9f && w > 0) px *= r.w * 0.9f / w;
    text_->draw(p, word, {r.centre().x, r.y + r.h * 0.8f}, px, ink, HAlign::kCentre,
                VAlign::kMiddle);
  }
}

// One layout element in its default look; screens draw their special elements themselves.
void Screens::element(const ui::Element& e, const FrameModel& m) {
  if (e.kind != ui::ElementKind::kButton) return;
  const Rect r = to_rect(e.rect);
  Color fill = kPanel, ink = kInk;
  if (e.id == "close" || e.id == "pin_close") {
    fill = kRed;
    ink = kWhite;
  } else if (e.id == "make_it" || e.id == "print" || e.id == "done" || e.id == "pin_ok" ||
             e.id == "print_yes") {
    fill = kGreen;
    ink = kWhite;
  } else if (e.id == "print_no") {
    fill = kOrange;
    ink = kWhite;
  } else if (e.id == "undo") {
    fill = m.can_undo ? kOrange : rgb(0xE5DED3);
    ink = m.can_undo ? kWhite : kSoftInk;
  } else if (e.id == "make_twin") {
    fill = kPurple;
    ink = kWhite;
  } else if (e.id == "add_part") {
    fill = kYellow;
  } else if (e.id == "staff_exit") {
    fill = kInk;
    ink = kWhite;
  } else if (starts_with(e.id, "tool_")) {
    static const char* kTools[] = {"tool_outline", "tool_plane", "tool_landmarks", "tool_midline"};
    const bool on = e.id == kTools[static_cast<int>(m.annotate.tool)];
    fill = on ? kBlue : kPanel;
    ink = on ? kWhite : kInk;
  } else if (starts_with(e.id, "part_")) {
    const int i = std::atoi(e.id.c_str() + 5);
    const bool on = i == m.annotate.selected_part;
    fill = on ? part_colour(i) : rgb(0xF1EDE6);
    ink = on ? kWhite : kInk;
    std::string word = e.label;
    if (i >= 0 && i < static_cast<int>(m.annotations.parts.size()) &&
        m.annotations.parts[static_cast<size_t>(i)].mirror_of) {
      word += " (twin)";
    }
    painter_->rounded_rect(r, r.h * 0.5f, fill);
    painter_->circle({r.x + r.h * 0.5f, r.centre().y}, r.h * 0.22f, on ? kWhite : part_colour(i));
    float px = mm(5);
    const float room = r.w - r.h * 1.1f;
    const float w = text_->measure(word, px);
    if (w > room && w > 0) px *= room / w;
    text_->draw(*painter_, word, {r.x + r.h * 0.9f, r.centre().y}, px, ink, HAlign::kLeft,
                VAlign::kMiddle);
    return;
  } else if (starts_with(e.id, "job_")) {
    fill = e.id.find("cancel") != std::string::npos    ? kRed
           : e.id.find("approve") != std::string::npos ? kGreen
                                                       : kBlue;
    ink = kWhite;
  }
  button(r, e.icon, e.label, fill, ink);
}

void Screens::draw_message(const std::string& message, float y) {
  if (message.empty()) return;
  Painter& p = *painter_;
  const float px = mm(6.5);
  const float w =
      std::min(0.9f * static_cast<float>(config_.width_px), text_->measure(message, px) + mm(14));
  const Rect r{(static_cast<float>(config_.width_px) - w) / 2, y, w, mm(13)};
  p.rounded_rect({r.x, r.y + mm(1), r.w, r.h}, r.h / 2, rgb(0x000000, 40));
  p.rounded_rect(r, r.h / 2, kYellow);
  text_in(r.inset(mm(2)), message, 6.5f, kInk);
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
  p.polyline({{c.x - size * 0.1f, c.y + size * 0.06f},
              {c.x, c.y + size * 0.12f},
              {c.x + size * 0.1f, c.y + size * 0.06f}},
             size * 0.025f, kInk);
}

void Screens::draw_attract(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  const float t = static_cast<float>(m.time_s);
  for (int i = 0; i < 18; ++i) {  // floating confetti
    const float fx = std::fmod(0.13f + 0.618f * static_cast<float>(i), 1.0f);
    const float fy = std::fmod(0.31f + 0.414f * static_cast<float>(i) + 0.03f * t, 1.0f);
    p.circle({fx * W, (1.0f - fy) * H}, mm(3.0 + i % 4), part_colour(i).with_alpha(110));
  }
  const ui::Element* title = m.layout.find("title");
  text_->draw(p, title ? title->label : "", {W / 2, 0.16f * H}, mm(12), kInk, HAlign::kCentre,
              VAlign::kMiddle);
  draw_creature({W / 2, 0.5f * H}, 0.36f * H, t);
  // The whole screen is the "touch" button; a pulsing pill says so.
  const ui::Element* touch = m.layout.find("touch");
  const float pulse = 0.5f + 0.5f * std::sin(t * 3.0f);
  const Rect prompt{0.3f * W, 0.8f * H, 0.4f * W, 0.13f * H};
  p.rounded_rect(prompt.inset(-pulse * mm(2)), prompt.h / 2, kOrange.with_alpha(90));
  p.rounded_rect(prompt, prompt.h / 2, kOrange);
  draw_icon(p, Icon::kStar, {prompt.x + prompt.h * 0.7f, prompt.centre().y}, prompt.h * 0.5f,
            kWhite);
  text_in({prompt.x + prompt.h * 1.1f, prompt.y, prompt.w - prompt.h * 1.4f, prompt.h},
          touch ? touch->label : "", 10, kWhite);
}

void Screens::draw_capture(const FrameModel& m) {
  Painter& p = *painter_;
  const ui::Element* vf_element = m.layout.find("viewfinder");
  const Rect vf = vf_element ? to_rect(vf_element->rect) : Rect{};
  p.rounded_rect(vf, mm(4), rgb(0x2B2540));
  Rect shown = vf;
  if (viewfinder_.texture) {
    const float s = std::min(vf.w / static_cast<float>(viewfinder_.size.width),
                             vf.h / static_cast<float>(viewfinder_.size.height));
    const float w = s * static_cast<float>(viewfinder_.size.width);
    const float h = s * static_cast<float>(viewfinder_.size.height);
    shown = {vf.x + (vf.w - w) / 2, vf.y + (vf.h - h) / 2, w, h};
    p.image(viewfinder_.texture->get(), shown);
  } else {
    text_->draw(p, "Starting the camera...", vf.centre(), mm(7), kWhite, HAlign::kCentre,
                VAlign::kMiddle);
  }
  // The frame guide: corner brackets where the sheet should go.
  const Rect guide = shown.inset(std::min(shown.w, shown.h) * 0.06f);
  const float arm = guide.h * 0.16f, th = mm(2.2);
  const Vec2 corners[4] = {{guide.x, guide.y},
                           {guide.x + guide.w, guide.y},
                           {guide.x + guide.w, guide.y + guide.h},
                           {guide.x, guide.y + guide.h}};
  for (int i = 0; i < 4; ++i) {
    const float sx = (i == 1 || i == 2) ? -1.0f : 1.0f, sy = (i >= 2) ? -1.0f : 1.0f;
    p.line(corners[i], {corners[i].x + sx * arm, corners[i].y}, th, kYellow);
    p.line(corners[i], {corners[i].x, corners[i].y + sy * arm}, th, kYellow);
  }
  text_->draw(p, "Show us your drawing!", {config_.width_px / 2.0f, 0.075f * config_.height_px},
              mm(11), kInk, HAlign::kCentre, VAlign::kMiddle);
  if (const ui::Element* g = m.layout.find("guidance")) {
    const std::string& words = m.message.empty() ? g->label : m.message;
    const Rect r = to_rect(g->rect).inset(mm(2));
    p.rounded_rect(r, mm(4), kPanel);
    p.rounded_rect({r.x, r.y, mm(3), r.h}, mm(1.5), kOrange);
    text_in(r.inset(mm(3)), words, 6.5f, kInk);
  }
  for (const ui::Element& e : m.layout.elements) {
    if (e.id == "shutter") {
      // The shutter: a big round button.
      const Rect r = to_rect(e.rect);
      const Vec2 c = r.centre();
      const float radius = std::min(r.w, r.h) * 0.47f;
      p.circle({c.x, c.y + mm(1)}, radius, rgb(0x000000, 40));
      p.circle(c, radius, kWhite);
      p.circle(c, radius * 0.86f, kOrange);
      draw_icon(p, Icon::kCamera, {c.x, c.y - radius * 0.15f}, radius * 0.75f, kWhite);
      text_->draw(p, e.label, {c.x, c.y + radius * 0.5f}, mm(5), kWhite, HAlign::kCentre,
                  VAlign::kMiddle);
    } else {
      element(e, m);
    }
  }
}

void Screens::draw_annotate(const FrameModel& m, bool flip_y) {
  Painter& p = *painter_;
  const ui::AnnotateView& a = m.annotate;
  for (const ui::Element& e : m.layout.elements) {
    if (e.kind == ui::ElementKind::kViewport) {
      p.rounded_rect(to_rect(e.rect), mm(3), kPanel);
    } else if (e.kind == ui::ElementKind::kView3d) {
      const Rect r = to_rect(e.rect);
      p.rounded_rect(r, mm(3), rgb(0xE9F1FF));
      text_->draw(p, "3D", {r.x + mm(3), r.y + mm(3)}, mm(5), kSoftInk, HAlign::kLeft,
                  VAlign::kTop);
      if (live_->empty()) {
        text_in(r.inset(mm(6)), "Draw a part to see it in 3D", 5, kSoftInk);
      }
    } else if (e.kind == ui::ElementKind::kSlider) {
      const Rect r = to_rect(e.rect);
      p.rounded_rect(r, r.h / 2, kPanel);
      const float x0 = r.x + r.h * 0.5f, x1 = r.x + r.w - r.h * 0.5f;
      const float f = static_cast<float>(std::clamp(a.slider_value, 0.0, 1.0));
      const float knob = x0 + f * (x1 - x0);
      p.line({x0, r.centre().y}, {x1, r.centre().y}, mm(2.5), rgb(0xE5DED3));
      p.line({x0, r.centre().y}, {knob, r.centre().y}, mm(2.5), kBlue);
      text_->draw(p, "thin", {r.x + r.h * 0.3f, r.y - mm(0.5)}, mm(4), kSoftInk, HAlign::kLeft,
                  VAlign::kBottom);
      text_->draw(p, "fat", {r.x + r.w - r.h * 0.3f, r.y - mm(0.5)}, mm(4), kSoftInk,
                  HAlign::kRight, VAlign::kBottom);
      p.circle({knob, r.centre().y + mm(0.8)}, r.h * 0.42f, rgb(0x000000, 40));
      p.circle({knob, r.centre().y}, r.h * 0.42f, kBlue);
      p.circle({knob, r.centre().y}, r.h * 0.16f, kWhite);
    } else if (e.kind == ui::ElementKind::kText && e.id == "message") {
      if (!e.label.empty() || !a.message.empty()) {
        const Rect r = to_rect(e.rect);
        p.rounded_rect(r, mm(3), kYellow);
        text_in(r.inset(mm(2)), a.message.empty() ? e.label : a.message, 5.5f, kInk);
      }
    } else {
      element(e, m);
    }
  }
  if (!m.layout.drawing) return;
  const ui::DrawingViewport& vp = *m.layout.drawing;
  if (drawing_.texture) p.image(drawing_.texture->get(), to_rect(vp.image_rect));
  auto screen = [&](const Point2& q) {
    const Eigen::Vector2d s = vp.to_screen(q);
    return Vec2{static_cast<float>(s.x()), static_cast<float>(s.y())};
  };
  auto vec = [](const Eigen::Vector2d& s) {
    return Vec2{static_cast<float>(s.x()), static_cast<float>(s.y())};
  };
  const float stroke_w = mm(1.1);
  for (size_t i = 0; i < m.annotations.parts.size(); ++i) {
    const PartAnnotation& part = m.annotations.parts[i];
    const bool selected = static_cast<int>(i) == a.selected_part;
    const Color c = part_colour(static_cast<int>(i));
    std::vector<Vec2> outline;
    for (const Point2& q : part.outline) outline.push_back(screen(q));
    if (selected) p.polyline(outline, stroke_w * 2.6f, kWhite.with_alpha(220), true);
    p.polyline(outline, selected ? stroke_w * 1.5f : stroke_w, c.with_alpha(selected ? 255 : 170),
               true);
    for (const LandmarkPair& pair : part.landmarks) {
      const Vec2 f = screen(pair.first), g = screen(pair.second);
      p.line(f, g, stroke_w * 0.6f, c.with_alpha(160));
      for (const Vec2& q : {f, g}) {
        p.circle(q, stroke_w * 2.6f, kWhite);
        p.circle(q, stroke_w * 1.9f, c);
      }
    }
    if (part.midline.size() >= 2) {
      std::vector<Vec2> mid;
      for (const Point2& q : part.midline) mid.push_back(screen(q));
      p.polyline(mid, stroke_w, c.with_alpha(selected ? 230 : 140));
    }
  }
  // The selected part's tool overlays, from the controller (screen px).
  const Color sel = part_colour(std::max(0, a.selected_part));
  if (a.rotated_circle) {
    const ui::Ellipse& e = *a.rotated_circle;
    const Vec2 c = vec(e.centre);
    const float axis = static_cast<float>(e.axis_deg) * kPi / 180.0f;
    p.ellipse(c, static_cast<float>(e.major), std::max(1.0f, static_cast<float>(e.minor)), axis,
              sel.with_alpha(60));
    p.circle(c, stroke_w * 2, sel);
  }
  if (a.drag_line) {
    p.line(vec(a.drag_line->first), vec(a.drag_line->second), stroke_w * 1.6f, kOrange);
    p.circle(vec(a.drag_line->second), stroke_w * 2.5f, kOrange);
  }
  for (size_t k = 0; k < a.midline_handles.size(); ++k) {
    const bool active = static_cast<int>(k) == a.active_handle;
    const float r = stroke_w * (active ? 3.4f : 2.2f);
    p.circle(vec(a.midline_handles[k]), r, kWhite);
    p.ring(vec(a.midline_handles[k]), r, stroke_w * 0.9f, sel);
  }
  if (a.stroke.size() >= 2) {
    std::vector<Vec2> trace;
    for (const Eigen::Vector2d& q : a.stroke) trace.push_back(vec(q));
    p.polyline(trace, stroke_w * 1.6f, kOrange);
  }
  if (a.pending_landmark) {
    p.ring(vec(*a.pending_landmark), stroke_w * 3.6f, stroke_w, kOrange);
    p.circle(vec(*a.pending_landmark), stroke_w * 1.6f, kOrange);
    if (a.landmark_finger) {
      p.line(vec(*a.pending_landmark), vec(*a.landmark_finger), stroke_w * 0.7f,
             kOrange.with_alpha(160));
    }
  }
  if (const ui::Element* live = m.layout.find("live_view")) {
    p.flush();
    live_->draw(to_rect(live->rect).inset(mm(5)), config_.width_px, config_.height_px, flip_y,
                0.6f * std::sin(static_cast<float>(m.time_s) * 0.8f), 0.15f, sel);
  }
}

void Screens::draw_build(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  const ui::Element* progress = m.layout.find("progress");
  text_->draw(p, (progress ? progress->label : std::string()) + "...", {W / 2, 0.1f * H}, mm(11),
              kInk, HAlign::kCentre, VAlign::kMiddle);
  const float t = static_cast<float>(m.time_s);
  draw_creature({W / 2, 0.5f * H}, 0.3f * H, t * 1.5f);
  const Vec2 c{W / 2, 0.87f * H};
  for (int i = 0; i < 8; ++i) {  // spinning dots
    const float a = t * 3.0f + static_cast<float>(i) * kPi / 4;
    p.circle({c.x + std::cos(a) * mm(8), c.y + std::sin(a) * mm(8)}, mm(1.2 + 0.25 * i),
             part_colour(i));
  }
  draw_message(m.message, 0.18f * H);
}

void Screens::draw_preview(const FrameModel& m, bool flip_y) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  text_->draw(p, "Here it is! Swipe to spin it", {W / 2, 0.075f * H}, mm(11), kInk, HAlign::kCentre,
              VAlign::kMiddle);
  for (const ui::Element& e : m.layout.elements) element(e, m);
  const ui::Element* tt_element = m.layout.find("turntable");
  if (!tt_element) return;
  const Rect tt = to_rect(tt_element->rect);
  p.ellipse({tt.centre().x, tt.y + tt.h * 0.92f}, tt.h * 0.5f, tt.h * 0.06f, 0, rgb(0x000000, 30));
  const float arrow = mm(18);
  draw_icon(p, Icon::kArrowLeft, {tt.x + arrow, tt.centre().y}, arrow, kOrange.with_alpha(200));
  draw_icon(p, Icon::kArrowRight, {tt.x + tt.w - arrow, tt.centre().y}, arrow,
            kOrange.with_alpha(200));
  if (preview_->empty()) text_in(tt, "Your creature is ready", 8, kSoftInk);
  draw_filament_panel(m);
  draw_message(m.message, 0.16f * H);
  p.flush();
  const float side = std::min(tt.w - 4 * arrow, tt.h);
  preview_->draw({tt.centre().x - side / 2, tt.y, side, tt.h * 0.95f}, config_.width_px,
                 config_.height_px, flip_y, m.turntable_yaw, 0.25f, rgb(0xC4B2FF));
}

void Screens::draw(const FrameModel& m, int width, int height, bool flip_y) {
  Painter& p = *painter_;
  p.begin_frame(width, height, flip_y);
  p.clear(kBackground);
  switch (m.state) {
    case kiosk::SessionState::kAttract:
      draw_attract(m);
      break;
    case kiosk::SessionState::kCapture:
      draw_capture(m);
      break;
    case kiosk::SessionState::kAnnotate:
      draw_annotate(m, flip_y);
      draw_message(m.message, 0.16f * static_cast<float>(config_.height_px));
      break;
    case kiosk::SessionState::kBuild:
      draw_build(m);
      break;
    case kiosk::SessionState::kPreview:
      draw_preview(m, flip_y);
      break;
    case kiosk::SessionState::kPrint:
      draw_print(m);
      break;
    case kiosk::SessionState::kTicket:
      draw_ticket(m);
      break;
    case kiosk::SessionState::kStaff:
      draw_staff(m);
      break;
  }
  if (m.print_confirm) draw_print_confirm(m);
  if (m.pin_pad) draw_pin_pad(m);
  if (m.idle_seconds_left) draw_countdown(*m.idle_seconds_left);
  p.flush();
}

}  // namespace cs::touch_ui
