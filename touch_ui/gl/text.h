// FreeType text for the painter: glyphs rasterised on demand at integer pixel sizes into one R8
// atlas texture (shelf packing), UTF-8 strings, kerning, alignment. Sizes given in millimetres go
// through ScreenMetrics (the configured screen size, docs/session.md screen.*_mm).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "render/expected.h"
#include "render/gl_resources.h"
#include "touch_ui/gl/painter.h"

namespace cs::touch_ui {

inline constexpr const char* kDefaultFontPath =
    "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";

// Pixels per millimetre of the configured screen.
struct ScreenMetrics {
  int width_px = 1920, height_px = 1080;
  double width_mm = 344, height_mm = 194;
  float px_per_mm() const {
    return static_cast<float>(0.5 * (width_px / width_mm + height_px / height_mm));
  }
  float mm(double millimetres) const { return static_cast<float>(millimetres) * px_per_mm(); }
};

enum class HAlign { kLeft, kCentre, kRight };
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

// Decodes UTF-8; malformed bytes become U+FFFD, never a crash.
std::vector<char32_t> decode_utf8(std::string_view text);

class GlyphAtlas {
 public:
  // Loads the font (FreeType) and makes the atlas texture; the GL context must be current.
  static render::Expected<std::unique_ptr<GlyphAtlas>> create(
      const std::filesystem::path& font = kDefaultFontPath, int atlas_size = 2048);
  ~GlyphAtlas();

  GLuint texture() const { return texture_.get(); }
  // Width of the text at this pixel size (advances and kerning).
  float measure(std::string_view utf8, float size_px);
  // Draws one line; the anchor is placed per the alignments. Returns the width drawn.
  float draw(Painter& painter, std::string_view utf8, Vec2 anchor, float size_px, Color color,
             HAlign h = HAlign::kLeft, VAlign v = VAlign::kBaseline);
  // Draws text wrapped at word boundaries into `max_width`, lines centred on anchor.x, the first
  // line's top at anchor.y. Returns the height used.
  float draw_wrapped(Painter& painter, std::string_view utf8, Vec2 anchor, float size_px,
                     float max_width, Color color);
  int glyphs_cached() const { return static_cast<int>(glyphs_.size()); }

 private:
  GlyphAtlas() = default;
  struct Glyph {
    float u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // atlas uv
    int width = 0, height = 0, left = 0, top = 0;
    float advance = 0;
    uint32_t index = 0;  // FreeType glyph index, for kerning
  };
  const Glyph& glyph(char32_t codepoint, int size_px);
  // Walks one line from pen position x, kerning included: fn(glyph, pen_x) per glyph. Returns the
  // pen position after the last glyph.
  template <typename Fn>
  float walk_line(std::string_view utf8, int size_px, float x, Fn&& fn);
  void set_size(int size_px);
  struct Metrics {
    float ascender = 0, descender = 0;
  };
  Metrics metrics(int size_px);

  void* library_ = nullptr;  // FT_Library
  void* face_ = nullptr;     // FT_Face
  int current_size_ = 0;
  render::GlTexture texture_;
  int atlas_size_ = 0;
  int shelf_x_ = 1, shelf_y_ = 1, shelf_h_ = 0;
  std::unordered_map<uint64_t, Glyph> glyphs_;
  std::unordered_map<int, Metrics> metrics_;
};

}  // namespace cs::touch_ui
