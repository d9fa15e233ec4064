// A small 2D painter on GLES 3 for the touch UI: filled rects, rounded rects, polylines, circles,
// ellipses, rings, textured images and text (text.h), all in screen pixels (origin top left,
// y down) of the current render target.
//
// Shapes are triangulated on the CPU into one vertex stream and drawn with one shader; a layer is
// one glDrawArrays, flushed when the image texture changes, when another GL user draws in between
// (the 3D views call flush() first) and at end_frame(). Needs its context current on the calling
// thread for every call, including the destructor.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <GLES3/gl3.h>

#include "render/expected.h"
#include "render/gl_resources.h"

namespace cs::touch_ui {

struct Color {
  uint8_t r = 0, g = 0, b = 0, a = 255;
  Color with_alpha(uint8_t alpha) const { return {r, g, b, alpha}; }
};
constexpr Color rgb(uint32_t hex, uint8_t alpha = 255) {
  return {static_cast<uint8_t>(hex >> 16), static_cast<uint8_t>(hex >> 8),
          static_cast<uint8_t>(hex), alpha};
}

struct Vec2 {
  float x = 0, y = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(Vec2 a, float s) { return {a.x * s, a.y * s}; }

struct Rect {
  float x = 0, y = 0, w = 0, h = 0;
  Vec2 centre() const { return {x + w / 2, y + h / 2}; }
  bool contains(float px, float py) const { return px >= x && px < x + w && py >= y && py < y + h; }
  Rect inset(float d) const { return {x + d, y + d, w - 2 * d, h - 2 * d}; }
};

class GlyphAtlas;  // text.h

class Painter {
 public:
  // Compiles the shader; the context must be current.
  static render::Expected<std::unique_ptr<Painter>> create();
  ~Painter();

  // Starts a frame on the bound framebuffer of `width` x `height` pixels. flip_y: the target's
  // row 0 is GL's bottom row (a scan-out buffer) rather than the top (an FBO read back with
  // read_color), so y is mirrored.
  void begin_frame(int width, int height, bool flip_y = false);
  void clear(Color color);
  // Draws what is batched (one draw call) and leaves the GL state as the 3D views expect.
  void flush();
  int draw_calls() const { return draw_calls_; }  // since begin_frame, for the tests
  int width() const { return width_; }
  int height() const { return height_; }

  void rect(const Rect& r, Color color);
  void rounded_rect(const Rect& r, float radius, Color color);
  // An outline of a rounded rect, `thickness` wide, inside r.
  void rounded_frame(const Rect& r, float radius, float thickness, Color color);
  void circle(Vec2 centre, float radius, Color color);
  void ellipse(Vec2 centre, float rx, float ry, float rotation_rad, Color color);
  void ring(Vec2 centre, float radius, float thickness, Color color);
  void line(Vec2 a, Vec2 b, float width, Color color);  // round caps
  void polyline(const std::vector<Vec2>& points, float width, Color color, bool closed = false);
  void triangle(Vec2 a, Vec2 b, Vec2 c, Color color);
  // A convex polygon (fan from the first point).
  void convex_polygon(const std::vector<Vec2>& points, Color color);
  // A texture (render::upload_texture: t = 1 is the image's top row) into `r`, tinted.
  void image(GLuint texture, const Rect& r, Color tint = {255, 255, 255, 255});
  // A glyph quad from the atlas (text.h uses it): screen rect and atlas uv rect.
  void glyph_quad(const Rect& r, float u0, float v0, float u1, float v1, Color color);
  void set_atlas(GLuint atlas_texture) { atlas_ = atlas_texture; }

 private:
  Painter() = default;
  struct Vertex {
    float x, y, u, v;
    uint8_t rgba[4];
    float kind;  // 0 solid, 1 glyph (alpha from the atlas), 2 image
  };
  void push(Vec2 p, Color c, float u = 0, float v = 0, float kind = 0);
  void use_image(GLuint texture);

  render::GlProgram program_;
  render::GlVertexArray vao_;
  render::GlBuffer vbo_;
  std::vector<Vertex> vertices_;
  GLuint atlas_ = 0, image_ = 0;
  GLint u_screen_ = -1, u_flip_ = -1;
  int width_ = 0, height_ = 0;
  bool flip_y_ = false;
  int draw_calls_ = 0;
};

}  // namespace cs::touch_ui
