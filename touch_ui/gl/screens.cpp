#include "touch_ui/gl/screens.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "firmware_host/claim_ticket.h"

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

Icon icon_named(const std::string& name) {
  static const std::pair<const char*, Icon> kIcons[] = {
      {"close", Icon::kClose},       {"cross", Icon::kClose},         {"camera", Icon::kCamera},
      {"pencil", Icon::kPencil},     {"printer", Icon::kPrint},       {"check", Icon::kCheck},
      {"repeat", Icon::kUndo},       {"exit", Icon::kArrowLeft},      {"outline", Icon::kOutline},
      {"plane", Icon::kPlane},       {"landmarks", Icon::kLandmarks}, {"midline", Icon::kMidline},
      {"undo", Icon::kUndo},         {"plus", Icon::kPlus},           {"twin", Icon::kTwin},
      {"depth_minus", Icon::kDepth}, {"depth_plus", Icon::kDepth},    {"magic", Icon::kStar},
      {"hand", Icon::kStar},         {"backspace", Icon::kBack},
  };
  for (const auto& [n, icon] : kIcons) {
    if (name == n) return icon;
  }
  return Icon::kNone;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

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

// What a filament printer will make: the toy in its filament colours on a card, the caption
// above, a swatch per filament below (its name on it, in ink that reads on the colour).
void Screens::draw_filament_panel(const FrameModel& m) {
  const ui::Element* panel = m.layout.find("filament_panel");
  if (!panel || !filament_.texture || m.filament_swatches.empty()) return;
  Painter& p = *painter_;
  if (const ui::Element* caption = m.layout.find("filament_caption")) {
    text_in(to_rect(caption->rect), caption->label, 8, kInk);
  }
  const Rect r = to_rect(panel->rect);
  p.rounded_rect({r.x, r.y + mm(1.0), r.w, r.h}, mm(5), rgb(0x000000, 40));
  p.rounded_rect(r, mm(5), filament_background_);
  p.image(filament_.texture->get(), r.inset(mm(2)));
  for (size_t k = 0; k < m.filament_swatches.size(); ++k) {
    const ui::Element* e = m.layout.find("filament_swatch_" + std::to_string(k));
    if (!e) continue;
    const Rect s = to_rect(e->rect);
    const FilamentSwatch& swatch = m.filament_swatches[k];
    const float luma = 0.3f * swatch.colour.r + 0.59f * swatch.colour.g + 0.11f * swatch.colour.b;
    // A thin dark rim (a pill behind the pill) keeps a white or yellow swatch visible.
    const float rim = mm(0.6);
    p.rounded_rect({s.x - rim, s.y - rim + mm(0.8), s.w + 2 * rim, s.h + 2 * rim}, s.h / 2 + rim,
                   rgb(0x000000, 40));
    p.rounded_rect(s.inset(-rim), s.h / 2 + rim, rgb(0x2B2540, 110));
    p.rounded_rect(s, s.h / 2, swatch.colour);
    text_in(s.inset(s.h * 0.2f), swatch.name, 6, luma > 140.f ? kInk : kWhite);
  }
}

void Screens::draw_print(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  const ui::Element* progress = m.layout.find("progress");
  text_->draw(p, progress ? progress->label : "", {W / 2, 0.1f * H}, mm(11), kInk, HAlign::kCentre,
              VAlign::kMiddle);
  draw_icon(p, Icon::kPrint, {W / 2, 0.45f * H}, 0.32f * H, kBlue);
  const Rect bar{0.25f * W, 0.72f * H, 0.5f * W, mm(9)};
  p.rounded_rect(bar, bar.h / 2, rgb(0xE5DED3));
  const float f = static_cast<float>(std::fmod(m.time_s * 0.5, 1.0));  // a band sweeping along
  const float bw = bar.w * 0.3f;
  p.rounded_rect({bar.x + f * (bar.w - bw), bar.y, bw, bar.h}, bar.h / 2, kBlue);
  draw_message(m.message, 0.82f * H);
}

void Screens::draw_ticket(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  text_->draw(p, "Done! Show this at the counter", {W / 2, 0.075f * H}, mm(11), kInk,
              HAlign::kCentre, VAlign::kMiddle);
  const ui::Element* qr = m.layout.find("qr");
  const ui::Element* code = m.layout.find("claim_code");
  if (qr) {
    const Rect r = to_rect(qr->rect);
    p.rounded_rect(r, mm(4), kPanel);
    if (qr_.texture) p.image(qr_.texture->get(), r.inset(mm(3)));
  }
  if (code) {
    const Rect r = to_rect(code->rect);
    p.rounded_rect(r, mm(5), kPanel);
    text_->draw(p, code->label, {r.centre().x, r.y + r.h * 0.14f}, mm(7), kSoftInk, HAlign::kCentre,
                VAlign::kMiddle);
    text_in({r.x, r.y + r.h * 0.22f, r.w, r.h * 0.3f}, m.claim_code.empty() ? "---" : m.claim_code,
            24, kInk);
    if (!m.ready_time.empty()) {
      text_in({r.x, r.y + r.h * 0.5f, r.w * 0.6f, r.h * 0.16f}, "Ready at " + m.ready_time, 9,
              kOrange);
    }
    // The printed figure's label, as on ticket.json.
    text_in({r.x, r.y + r.h * 0.7f, r.w * 0.6f, r.h * 0.12f}, kiosk::kAgeWarning, 6, kSoftInk);
    // The drawing's thumbnail in the card's lower right corner.
    if (thumbnail_.texture) {
      const float side = r.h * 0.4f;
      const float s = std::min(side / static_cast<float>(thumbnail_.size.width),
                               side / static_cast<float>(thumbnail_.size.height));
      const float w = s * static_cast<float>(thumbnail_.size.width);
      const float h = s * static_cast<float>(thumbnail_.size.height);
      p.image(thumbnail_.texture->get(), {r.x + r.w - w - mm(5), r.y + r.h - h - mm(5), w, h});
    }
  }
  for (const ui::Element& e : m.layout.elements) element(e, m);
  draw_message(m.message, 0.17f * H);
}

void Screens::draw_staff(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  text_->draw(p, "Staff: print jobs", {W / 2, 0.075f * H}, mm(8), kInk, HAlign::kCentre,
              VAlign::kMiddle);
  if (m.staff_jobs.empty()) {
    text_->draw(p, "No jobs", {W / 2, 0.4f * H}, mm(8), kSoftInk, HAlign::kCentre, VAlign::kMiddle);
  }
  for (const ui::Element& e : m.layout.elements) {
    if (!starts_with(e.id, "job_")) {
      element(e, m);
      continue;
    }
    const int row = std::atoi(e.id.c_str() + 4);
    if (row >= static_cast<int>(m.staff_jobs.size())) continue;  // rows without a job
    if (e.kind == ui::ElementKind::kText) {
      const Rect r = to_rect(e.rect);
      p.rounded_rect(r, mm(2), row % 2 ? rgb(0xFBF7F0) : kPanel);
      const printer::ToyChecks* toy = static_cast<size_t>(row) < m.staff_job_toys.size() &&
                                              m.staff_job_toys[static_cast<size_t>(row)].known()
                                          ? &m.staff_job_toys[static_cast<size_t>(row)]
                                          : nullptr;
      // With the toy's checks the job line moves up and they go under it.
      text_->draw(p, m.staff_jobs[static_cast<size_t>(row)],
                  {r.x + mm(4), toy ? r.y + r.h * 0.36f : r.centre().y}, mm(5), kInk, HAlign::kLeft,
                  VAlign::kMiddle);
      if (toy) draw_toy_checks(*toy, {r.x + mm(4), r.y + r.h * 0.78f});
      // A filament job: what it prints, at the row's right end.
      if (static_cast<size_t>(row) < staff_previews_.size() &&
          staff_previews_[static_cast<size_t>(row)].texture) {
        const Rect thumb{r.x + r.w - r.h, r.y, r.h, r.h};
        p.rounded_rect(thumb, mm(2), row % 2 ? rgb(0xFBF7F0) : kPanel);  // over a long line
        p.image(staff_previews_[static_cast<size_t>(row)].texture->get(), thumb.inset(mm(1)));
      }
    } else {
      element(e, m);
    }
  }
  draw_message(m.message, 0.86f * H);
}

// "tips at 14.2°, on a plinth" in soft ink (under the 10° the build aims for: in red), then
// "small part: ear_left, tail" in red.
void Screens::draw_toy_checks(const printer::ToyChecks& toy, Vec2 at) {
  Painter& p = *painter_;
  const float size = mm(3.5);
  std::string stands;
  if (toy.tipping_angle_deg >= 0) {
    char angle[48];
    std::snprintf(angle, sizeof angle, "tips at %.1f°", toy.tipping_angle_deg);
    stands = angle;
  }
  if (toy.plinth) stands += stands.empty() ? "on a plinth" : ", on a plinth";
  float x = at.x;
  if (!stands.empty()) {
    const bool tips_early = toy.tipping_angle_deg >= 0 && toy.tipping_angle_deg < 10;
    x += text_->draw(p, stands, {x, at.y}, size, tips_early ? kRed : kSoftInk, HAlign::kLeft,
                     VAlign::kMiddle) +
         mm(3);
  }
  if (toy.small_parts.empty()) return;
  std::string parts = "small part: ";
  for (size_t i = 0; i < toy.small_parts.size(); ++i) parts += (i ? ", " : "") + toy.small_parts[i];
  text_->draw(p, parts, {x, at.y}, size, kRed, HAlign::kLeft, VAlign::kMiddle);
}

void Screens::draw_pin_pad(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  p.rect({0, 0, W, H}, rgb(0x1E1A2E, 215));
  text_->draw(p, "Staff PIN", {W / 2, 0.075f * H}, mm(8), kWhite, HAlign::kCentre, VAlign::kMiddle);
  for (const ui::Element& e : m.pin_pad->elements) {
    if (e.id == "pin_display") {
      const Rect r = to_rect(e.rect);
      p.rounded_rect(r, r.h * 0.25f, kPanel);
      for (size_t i = 0; i < m.pin_digits.size(); ++i) {
        const float x =
            r.centre().x +
            (static_cast<float>(i) - 0.5f * static_cast<float>(m.pin_digits.size() - 1)) * mm(8);
        p.circle({x, r.centre().y}, mm(2.2), kInk);
      }
    } else {
      element(e, m);
    }
  }
}

void Screens::draw_print_confirm(const FrameModel& m) {
  Painter& p = *painter_;
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  p.rect({0, 0, W, H}, rgb(0x1E1A2E, 150));
  for (const ui::Element& e : m.print_confirm->elements) {
    const Rect r = to_rect(e.rect);
    if (e.id == "print_card") {
      p.rounded_rect(r, mm(6), kPanel);
    } else if (e.id == "print_question") {
      text_->draw(p, e.label, r.centre(), std::min(mm(12), r.h * 0.7f), kInk, HAlign::kCentre,
                  VAlign::kMiddle);
    } else {
      element(e, m);
    }
  }
}

void Screens::draw_countdown(int seconds) {
  const float W = static_cast<float>(config_.width_px), H = static_cast<float>(config_.height_px);
  Painter& p = *painter_;
  p.rect({0, 0, W, H}, rgb(0x1E1A2E, 150));
  const Rect card{0.3f * W, 0.25f * H, 0.4f * W, 0.5f * H};
  p.rounded_rect(card, mm(6), kPanel);
  text_->draw(p, "Still there?", {card.centre().x, card.y + card.h * 0.18f}, mm(10), kInk,
              HAlign::kCentre, VAlign::kMiddle);
  const Vec2 c{card.centre().x, card.y + card.h * 0.52f};
  p.circle(c, card.h * 0.22f, kOrange);
  text_->draw(p, std::to_string(std::max(0, seconds)), c, mm(16), kWhite, HAlign::kCentre,
              VAlign::kMiddle);
  text_->draw(p, "Touch the screen to keep going", {card.centre().x, card.y + card.h * 0.86f},
              mm(5.5), kSoftInk, HAlign::kCentre, VAlign::kMiddle);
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
