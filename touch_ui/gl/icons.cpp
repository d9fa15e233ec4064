#include "touch_ui/gl/icons.h"

#include <cmath>
#include <numbers>
#include <vector>

namespace cs::touch_ui {
namespace {
constexpr float kPi = std::numbers::pi_v<float>;

std::vector<Vec2> arc(Vec2 c, float r, float a0, float a1, int n) {
  std::vector<Vec2> out;
  for (int i = 0; i <= n; ++i) {
    const float t = a0 + (a1 - a0) * static_cast<float>(i) / static_cast<float>(n);
    out.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
  }
  return out;
}

void arrow_head(Painter& p, Vec2 tip, Vec2 dir, float len, Color color) {
  const float l = std::hypot(dir.x, dir.y);
  const Vec2 d{dir.x / l, dir.y / l}, n{-d.y, d.x};
  p.triangle(tip, tip - d * len + n * (len * 0.7f), tip - d * len - n * (len * 0.7f), color);
}
}  // namespace

void draw_icon(Painter& p, Icon icon, Vec2 c, float size, Color color) {
  const float s = size / 2;                      // half side
  const float w = std::max(2.0f, size * 0.09f);  // stroke width
  switch (icon) {
    case Icon::kCamera: {
      p.rounded_rect({c.x - s * 0.9f, c.y - s * 0.5f, s * 1.8f, s * 1.3f}, s * 0.2f, color);
      p.rect({c.x - s * 0.35f, c.y - s * 0.75f, s * 0.7f, s * 0.3f}, color);
      // The lens: a dark ring that reads on any button colour.
      p.ring({c.x, c.y + s * 0.15f}, s * 0.45f, s * 0.16f, rgb(0x000000, 110));
      p.circle({c.x, c.y + s * 0.15f}, s * 0.12f, rgb(0x000000, 110));
      break;
    }
    case Icon::kOutline: {
      std::vector<Vec2> blob;
      for (int i = 0; i <= 40; ++i) {
        const float t = 2 * kPi * static_cast<float>(i) / 40.0f;
        const float r = s * (0.62f + 0.12f * std::sin(3 * t));
        blob.push_back(
            {c.x - s * 0.1f + r * std::cos(t), c.y + s * 0.05f + r * 0.8f * std::sin(t)});
      }
      p.polyline(blob, w, color, true);
      // Pencil tip at the loop.
      p.line({c.x + s * 0.45f, c.y - s * 0.45f}, {c.x + s * 0.9f, c.y - s * 0.9f}, w * 2.2f, color);
      break;
    }
    case Icon::kPencil: {
      p.line({c.x - s * 0.55f, c.y + s * 0.55f}, {c.x + s * 0.6f, c.y - s * 0.6f}, w * 2.6f, color);
      p.triangle({c.x - s * 0.9f, c.y + s * 0.9f}, {c.x - s * 0.75f, c.y + s * 0.3f},
                 {c.x - s * 0.3f, c.y + s * 0.75f}, color);
      break;
    }
    case Icon::kPlane: {
      p.ellipse({c.x, c.y}, s * 0.85f, s * 0.45f, 0, color.with_alpha(90));
      for (int i = 0; i < 5; ++i) {
        const float y0 = c.y - s + static_cast<float>(i) * s * 0.42f;
        p.line({c.x, y0}, {c.x, y0 + s * 0.24f}, w, color);
      }
      arrow_head(p, {c.x + s * 0.95f, c.y}, {1, 0}, s * 0.35f, color);
      arrow_head(p, {c.x - s * 0.95f, c.y}, {-1, 0}, s * 0.35f, color);
      break;
    }
    case Icon::kLandmarks: {
      p.line({c.x - s * 0.6f, c.y + s * 0.4f}, {c.x + s * 0.6f, c.y - s * 0.4f}, w, color);
      p.circle({c.x - s * 0.6f, c.y + s * 0.4f}, s * 0.28f, color);
      p.circle({c.x + s * 0.6f, c.y - s * 0.4f}, s * 0.28f, color);
      break;
    }
    case Icon::kMidline: {
      std::vector<Vec2> curve;
      for (int i = 0; i <= 24; ++i) {
        const float t = static_cast<float>(i) / 24.0f;
        curve.push_back({c.x - s * 0.85f + t * s * 1.7f, c.y + s * 0.35f * std::sin(t * 2 * kPi)});
      }
      p.polyline(curve, w, color);
      for (float t : {0.0f, 0.5f, 1.0f}) {
        p.ring({c.x - s * 0.85f + t * s * 1.7f, c.y + s * 0.35f * std::sin(t * 2 * kPi)}, s * 0.2f,
               w, color);
      }
      break;
    }
    case Icon::kUndo: {
      p.polyline(arc({c.x + s * 0.05f, c.y + s * 0.1f}, s * 0.6f, -kPi * 0.95f, kPi * 0.6f, 24),
                 w * 1.4f, color);
      arrow_head(p, {c.x - s * 0.6f, c.y + s * 0.15f}, {0.15f, 1}, s * 0.4f, color);
      break;
    }
    case Icon::kTwin: {
      p.ellipse({c.x - s * 0.42f, c.y}, s * 0.35f, s * 0.6f, 0, color);
      p.ellipse({c.x + s * 0.42f, c.y}, s * 0.35f, s * 0.6f, 0, color.with_alpha(110));
      p.line({c.x, c.y - s * 0.9f}, {c.x, c.y + s * 0.9f}, w * 0.6f, color);
      break;
    }
    case Icon::kPrint: {
      p.rect({c.x - s * 0.5f, c.y - s * 0.9f, s, s * 0.5f}, color);
      p.rounded_rect({c.x - s * 0.9f, c.y - s * 0.35f, s * 1.8f, s * 0.9f}, s * 0.15f, color);
      p.rect({c.x - s * 0.55f, c.y + s * 0.2f, s * 1.1f, s * 0.7f}, {255, 255, 255, 255});
      p.rect({c.x - s * 0.4f, c.y + s * 0.4f, s * 0.8f, w * 0.7f}, color);
      p.rect({c.x - s * 0.4f, c.y + s * 0.62f, s * 0.8f, w * 0.7f}, color);
      break;
    }
    case Icon::kCheck: {
      p.polyline({{c.x - s * 0.75f, c.y},
                  {c.x - s * 0.2f, c.y + s * 0.55f},
                  {c.x + s * 0.8f, c.y - s * 0.6f}},
                 w * 2.0f, color);
      break;
    }
    case Icon::kArrowLeft:
    case Icon::kArrowRight: {
      const float dir = icon == Icon::kArrowRight ? 1.0f : -1.0f;
      p.line({c.x - dir * s * 0.8f, c.y}, {c.x + dir * s * 0.2f, c.y}, w * 2.0f, color);
      arrow_head(p, {c.x + dir * s * 0.85f, c.y}, {dir, 0}, s * 0.7f, color);
      break;
    }
    case Icon::kClose: {
      p.line({c.x - s * 0.6f, c.y - s * 0.6f}, {c.x + s * 0.6f, c.y + s * 0.6f}, w * 2.0f, color);
      p.line({c.x - s * 0.6f, c.y + s * 0.6f}, {c.x + s * 0.6f, c.y - s * 0.6f}, w * 2.0f, color);
      break;
    }
    case Icon::kDepth: {
      p.line({c.x, c.y - s * 0.5f}, {c.x, c.y + s * 0.5f}, w * 1.6f, color);
      arrow_head(p, {c.x, c.y - s * 0.95f}, {0, -1}, s * 0.45f, color);
      arrow_head(p, {c.x, c.y + s * 0.95f}, {0, 1}, s * 0.45f, color);
      break;
    }
    case Icon::kBack: {
      p.convex_polygon({{c.x - s * 0.9f, c.y},
                        {c.x - s * 0.4f, c.y - s * 0.55f},
                        {c.x + s * 0.9f, c.y - s * 0.55f},
                        {c.x + s * 0.9f, c.y + s * 0.55f},
                        {c.x - s * 0.4f, c.y + s * 0.55f}},
                       color);
      break;
    }
    case Icon::kNone:
      break;
    case Icon::kPlus: {
      p.line({c.x - s * 0.7f, c.y}, {c.x + s * 0.7f, c.y}, w * 2.0f, color);
      p.line({c.x, c.y - s * 0.7f}, {c.x, c.y + s * 0.7f}, w * 2.0f, color);
      break;
    }
    case Icon::kStar: {
      std::vector<Vec2> pts;
      for (int i = 0; i < 10; ++i) {
        const float t = -kPi / 2 + static_cast<float>(i) * kPi / 5;
        const float r = i % 2 == 0 ? s : s * 0.45f;
        pts.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
      }
      for (int i = 0; i < 10; ++i)
        p.triangle(c, pts[static_cast<size_t>(i)], pts[static_cast<size_t>((i + 1) % 10)], color);
      break;
    }
  }
}

}  // namespace cs::touch_ui
