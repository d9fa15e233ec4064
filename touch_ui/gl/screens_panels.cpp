// The print, ticket and staff panels of the screens, the filament panel of the preview and the
// overlays (PIN pad, "Print this one?", the idle countdown); the session screens are in
// screens.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "session/session_ui.h"  // kAgeWarning
#include "touch_ui/gl/internal/screens_style.h"
#include "touch_ui/gl/screens.h"

namespace cs::touch_ui {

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

}  // namespace cs::touch_ui
