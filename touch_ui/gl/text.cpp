#include "touch_ui/gl/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

std::vector<char32_t> decode_utf8(std::string_view s) {
  std::vector<char32_t> out;
  out.reserve(s.size());
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    char32_t cp = 0;
    if (c < 0x80) {
      cp = c;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3;
      cp = c & 0x07;
    } else {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    if (i + static_cast<size_t>(extra) >= s.size()) {  // truncated sequence at the end
      out.push_back(0xFFFD);
      break;
    }
    bool ok = true;
    for (int k = 1; k <= extra; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
      if ((cc & 0xC0) != 0x80) {
        ok = false;
        break;
      }
      cp = (cp << 6) | (cc & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(cp > 0x10FFFF ? 0xFFFD : cp);
    i += static_cast<size_t>(extra) + 1;
  }
  return out;
}

render::Expected<std::unique_ptr<GlyphAtlas>> GlyphAtlas::create(const std::filesystem::path& font,
                                                                 int atlas_size) {
  std::unique_ptr<GlyphAtlas> atlas(new GlyphAtlas);
  FT_Library library = nullptr;
  if (FT_Init_FreeType(&library) != 0)
    return Unexpected(Error{RenderErrc::kResource, "FreeType failed to initialise"});
  atlas->library_ = library;
  FT_Face face = nullptr;
  if (FT_New_Face(library, font.c_str(), 0, &face) != 0) {
    return Unexpected(Error{RenderErrc::kIo, "cannot load the font " + font.string() +
                                                 " (is fonts-dejavu-core installed?)"});
  }
  atlas->face_ = face;
  atlas->atlas_size_ = atlas_size;
  atlas->texture_ = render::make_texture();
  glBindTexture(GL_TEXTURE_2D, atlas->texture_.get());
  std::vector<uint8_t> zeros(static_cast<size_t>(atlas_size) * static_cast<size_t>(atlas_size), 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas_size, atlas_size, 0, GL_RED, GL_UNSIGNED_BYTE,
               zeros.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (render::Status s = render::check_gl_errors("glyph atlas"); !s) {
    return Unexpected(s.error());
  }
  return atlas;
}

GlyphAtlas::~GlyphAtlas() {
  if (face_) FT_Done_Face(static_cast<FT_Face>(face_));
  if (library_) FT_Done_FreeType(static_cast<FT_Library>(library_));
}

void GlyphAtlas::set_size(int size_px) {
  if (size_px != current_size_) {
    FT_Set_Pixel_Sizes(static_cast<FT_Face>(face_), 0, static_cast<FT_UInt>(size_px));
    current_size_ = size_px;
  }
}

GlyphAtlas::Metrics GlyphAtlas::metrics(int size_px) {
  if (auto it = metrics_.find(size_px); it != metrics_.end()) return it->second;
  set_size(size_px);
  const FT_Size_Metrics& m = static_cast<FT_Face>(face_)->size->metrics;
  Metrics out{static_cast<float>(m.ascender) / 64.0f, static_cast<float>(-m.descender) / 64.0f};
  metrics_[size_px] = out;
  return out;
}

const GlyphAtlas::Glyph& GlyphAtlas::glyph(char32_t cp, int size_px) {
  const uint64_t key = (static_cast<uint64_t>(size_px) << 32) | cp;
  if (auto it = glyphs_.find(key); it != glyphs_.end()) return it->second;
  auto* face = static_cast<FT_Face>(face_);
  set_size(size_px);
  Glyph g;
  FT_UInt index = FT_Get_Char_Index(face, cp);
  if (index == 0) index = FT_Get_Char_Index(face, 0xFFFD);
  g.index = index;
  if (FT_Load_Glyph(face, index, FT_LOAD_RENDER) == 0) {
    const FT_GlyphSlot slot = face->glyph;
    const FT_Bitmap& bm = slot->bitmap;
    g.width = static_cast<int>(bm.width);
    g.height = static_cast<int>(bm.rows);
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.advance = static_cast<float>(slot->advance.x) / 64.0f;
    if (g.width > 0 && g.height > 0 && g.width + 2 < atlas_size_ && g.height + 2 < atlas_size_) {
      if (shelf_x_ + g.width + 1 >= atlas_size_) {
        shelf_x_ = 1;
        shelf_y_ += shelf_h_ + 1;
        shelf_h_ = 0;
      }
      if (shelf_y_ + g.height + 1 >= atlas_size_) {
        // Full: start over (the glyphs of the screens shown fit many times over).
        glyphs_.clear();
        shelf_x_ = shelf_y_ = 1;
        shelf_h_ = 0;
      }
      std::vector<uint8_t> pixels(static_cast<size_t>(g.width) * static_cast<size_t>(g.height));
      for (int r = 0; r < g.height; ++r) {
        std::copy_n(bm.buffer + static_cast<ptrdiff_t>(r) * bm.pitch, g.width,
                    pixels.data() + static_cast<ptrdiff_t>(r) * g.width);
      }
      glBindTexture(GL_TEXTURE_2D, texture_.get());
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexSubImage2D(GL_TEXTURE_2D, 0, shelf_x_, shelf_y_, g.width, g.height, GL_RED,
                      GL_UNSIGNED_BYTE, pixels.data());
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      const float s = static_cast<float>(atlas_size_);
      g.u0 = static_cast<float>(shelf_x_) / s;
      g.v0 = static_cast<float>(shelf_y_) / s;
      g.u1 = static_cast<float>(shelf_x_ + g.width) / s;
      g.v1 = static_cast<float>(shelf_y_ + g.height) / s;
      shelf_x_ += g.width + 1;
      shelf_h_ = std::max(shelf_h_, g.height);
    } else {
      g.width = g.height = 0;
    }
  }
  return glyphs_.emplace(key, g).first->second;
}

template <typename Fn>
float GlyphAtlas::walk_line(std::string_view utf8, int size_px, float x, Fn&& fn) {
  auto* face = static_cast<FT_Face>(face_);
  uint32_t previous = 0;
  for (char32_t cp : decode_utf8(utf8)) {
    const Glyph& g = glyph(cp, size_px);
    if (previous != 0 && FT_HAS_KERNING(face)) {
      set_size(size_px);
      FT_Vector k;
      if (FT_Get_Kerning(face, previous, g.index, FT_KERNING_DEFAULT, &k) == 0) {
        x += static_cast<float>(k.x) / 64.0f;
      }
    }
    fn(g, x);
    x += g.advance;
    previous = g.index;
  }
  return x;
}

float GlyphAtlas::measure(std::string_view utf8, float size_px) {
  const int size = std::max(1, static_cast<int>(std::lround(size_px)));
  return walk_line(utf8, size, 0.0f, [](const Glyph&, float) {});
}

float GlyphAtlas::draw(Painter& painter, std::string_view utf8, Vec2 anchor, float size_px,
                       Color color, HAlign h, VAlign v) {
  const int size = std::max(1, static_cast<int>(std::lround(size_px)));
  const float width = measure(utf8, size_px);
  const Metrics m = metrics(size);
  float x = anchor.x;
  if (h == HAlign::kCentre) x -= width / 2;
  if (h == HAlign::kRight) x -= width;
  float baseline = anchor.y;
  if (v == VAlign::kTop) baseline += m.ascender;
  if (v == VAlign::kMiddle) baseline += (m.ascender - m.descender) / 2;
  if (v == VAlign::kBottom) baseline -= m.descender;
  x = std::round(x);
  baseline = std::round(baseline);
  painter.set_atlas(texture_.get());
  walk_line(utf8, size, x, [&](const Glyph& g, float pen_x) {
    if (g.width <= 0) return;
    const Rect r{std::round(pen_x) + static_cast<float>(g.left),
                 baseline - static_cast<float>(g.top), static_cast<float>(g.width),
                 static_cast<float>(g.height)};
    painter.glyph_quad(r, g.u0, g.v0, g.u1, g.v1, color);
  });
  return width;
}

float GlyphAtlas::draw_wrapped(Painter& painter, std::string_view utf8, Vec2 anchor, float size_px,
                               float max_width, Color color) {
  std::vector<std::string> lines;
  std::string current;
  size_t i = 0;
  while (i <= utf8.size()) {
    size_t end = utf8.find(' ', i);
    if (end == std::string_view::npos) end = utf8.size();
    const std::string word(utf8.substr(i, end - i));
    const std::string candidate = current.empty() ? word : current + " " + word;
    if (!current.empty() && measure(candidate, size_px) > max_width) {
      lines.push_back(current);
      current = word;
    } else {
      current = candidate;
    }
    i = end + 1;
  }
  if (!current.empty()) lines.push_back(current);
  const float line_height = size_px * 1.25f;
  float y = anchor.y;
  for (const std::string& line : lines) {
    draw(painter, line, {anchor.x, y}, size_px, color, HAlign::kCentre, VAlign::kTop);
    y += line_height;
  }
  return y - anchor.y;
}

}  // namespace cs::touch_ui
