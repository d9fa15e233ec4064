#include "touch_ui/gl/painter.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace cs::touch_ui {

using render::Error;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec2 position;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 colour;
layout(location = 3) in float kind;
uniform vec2 screen;
uniform float flip;
out vec2 v_uv;
out vec4 v_colour;
flat out int v_kind;
void main() {
  vec2 ndc = vec2(2.0 * position.x / screen.x - 1.0, 1.0 - 2.0 * position.y / screen.y);
  ndc.y *= flip;
  gl_Position = vec4(ndc, 0.0, 1.0);
  v_uv = uv;
  v_colour = colour;
  v_kind = int(kind + 0.5);
})";

constexpr const char* kFragmentShader = R"(#version 300 es
precision mediump float;
in vec2 v_uv;
in vec4 v_colour;
flat in int v_kind;
uniform sampler2D atlas;
uniform sampler2D image;
out vec4 fragment;
void main() {
  if (v_kind == 1) {
    fragment = vec4(v_colour.rgb, v_colour.a * texture(atlas, v_uv).r);
  } else if (v_kind == 2) {
    fragment = texture(image, v_uv) * v_colour;
  } else {
    fragment = v_colour;
  }
})";

// Segments for a full circle of this radius: the chords stay within 0.25 px of the circle.
int segments_for(float radius) {
  if (radius <= 0.5f) return 12;
  const float step = std::acos(std::max(-1.0f, 1.0f - 0.25f / radius));
  return std::clamp(static_cast<int>(std::ceil(2 * kPi / step)), 12, 160);
}

}  // namespace

render::Expected<std::unique_ptr<Painter>> Painter::create() {
  auto program = render::link_program(kVertexShader, kFragmentShader);
  if (!program)
    return Unexpected(Error{program.error().code, "painter shader: " + program.error().message});
  std::unique_ptr<Painter> p(new Painter);
  p->program_ = std::move(*program);
  p->vao_ = render::make_vertex_array();
  p->vbo_ = render::make_buffer();
  const GLuint prog = p->program_.get();
  p->u_screen_ = glGetUniformLocation(prog, "screen");
  p->u_flip_ = glGetUniformLocation(prog, "flip");
  glUseProgram(prog);
  glUniform1i(glGetUniformLocation(prog, "atlas"), 0);
  glUniform1i(glGetUniformLocation(prog, "image"), 1);
  glBindVertexArray(p->vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, p->vbo_.get());
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, x)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, u)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, rgba)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, kind)));
  glBindVertexArray(0);
  if (render::Status s = render::check_gl_errors("painter setup"); !s) {
    return Unexpected(s.error());
  }
  p->vertices_.reserve(1 << 16);
  return p;
}

Painter::~Painter() = default;

void Painter::begin_frame(int width, int height, bool flip_y) {
  width_ = width;
  height_ = height;
  flip_y_ = flip_y;
  draw_calls_ = 0;
  vertices_.clear();
  image_ = 0;
  glViewport(0, 0, width, height);
}

void Painter::clear(Color c) {
  vertices_.clear();
  glClearColor(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, c.a / 255.0f);
  glClearDepthf(1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Painter::flush() {
  if (vertices_.empty()) return;
  glViewport(0, 0, width_, height_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(program_.get());
  glUniform2f(u_screen_, static_cast<float>(width_), static_cast<float>(height_));
  glUniform1f(u_flip_, flip_y_ ? -1.0f : 1.0f);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, image_);
  glActiveTexture(GL_TEXTURE0);
  glBindVertexArray(vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, vbo_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(Vertex)),
               vertices_.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices_.size()));
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  ++draw_calls_;
  vertices_.clear();
}

void Painter::push(Vec2 p, Color c, float u, float v, float kind) {
  vertices_.push_back({p.x, p.y, u, v, {c.r, c.g, c.b, c.a}, kind});
}

void Painter::use_image(GLuint texture) {
  if (texture != image_) {
    // A layer may hold one image: another one starts a new layer.
    bool has_image = false;
    for (const Vertex& v : vertices_) {
      if (v.kind > 1.5f) {
        has_image = true;
        break;
      }
    }
    if (has_image) flush();
    image_ = texture;
  }
}

void Painter::triangle(Vec2 a, Vec2 b, Vec2 c, Color color) {
  push(a, color);
  push(b, color);
  push(c, color);
}

void Painter::rect(const Rect& r, Color color) {
  const Vec2 a{r.x, r.y}, b{r.x + r.w, r.y}, c{r.x + r.w, r.y + r.h}, d{r.x, r.y + r.h};
  triangle(a, b, c, color);
  triangle(a, c, d, color);
}

void Painter::convex_polygon(const std::vector<Vec2>& points, Color color) {
  for (size_t i = 1; i + 1 < points.size(); ++i)
    triangle(points[0], points[i], points[i + 1], color);
}

namespace {
// The outline of a rounded rect, clockwise on screen, starting at the top-left arc.
std::vector<Vec2> rounded_outline(const Rect& r, float radius) {
  radius = std::clamp(radius, 0.0f, std::min(r.w, r.h) / 2);
  const int n = std::max(3, segments_for(radius) / 4);
  const Vec2 corners[4] = {{r.x + radius, r.y + radius},
                           {r.x + r.w - radius, r.y + radius},
                           {r.x + r.w - radius, r.y + r.h - radius},
                           {r.x + radius, r.y + r.h - radius}};
  std::vector<Vec2> out;
  out.reserve(static_cast<size_t>(4 * (n + 1)));
  for (int k = 0; k < 4; ++k) {
    const float start = kPi + k * kPi / 2;  // left, top, right, bottom in y-down screen terms
    for (int i = 0; i <= n; ++i) {
      const float t = start + (kPi / 2) * static_cast<float>(i) / static_cast<float>(n);
      out.push_back({corners[k].x + radius * std::cos(t), corners[k].y + radius * std::sin(t)});
    }
  }
  return out;
}
}  // namespace

void Painter::rounded_rect(const Rect& r, float radius, Color color) {
  if (r.w <= 0 || r.h <= 0) return;
  std::vector<Vec2> outline = rounded_outline(r, radius);
  const Vec2 c = r.centre();
  for (size_t i = 0; i < outline.size(); ++i) {
    triangle(c, outline[i], outline[(i + 1) % outline.size()], color);
  }
}

void Painter::rounded_frame(const Rect& r, float radius, float thickness, Color color) {
  if (r.w <= 0 || r.h <= 0) return;
  const std::vector<Vec2> outer = rounded_outline(r, radius);
  const std::vector<Vec2> inner =
      rounded_outline(r.inset(thickness), std::max(0.0f, radius - thickness));
  const size_t n = outer.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    triangle(outer[i], outer[j], inner[j], color);
    triangle(outer[i], inner[j], inner[i], color);
  }
}

void Painter::ellipse(Vec2 c, float rx, float ry, float rotation, Color color) {
  const int n = segments_for(std::max(rx, ry));
  const float cr = std::cos(rotation), sr = std::sin(rotation);
  auto at = [&](int i) {
    const float t = 2 * kPi * static_cast<float>(i) / static_cast<float>(n);
    const float x = rx * std::cos(t), y = ry * std::sin(t);
    return Vec2{c.x + cr * x - sr * y, c.y + sr * x + cr * y};
  };
  Vec2 prev = at(0);
  for (int i = 1; i <= n; ++i) {
    const Vec2 next = at(i);
    triangle(c, prev, next, color);
    prev = next;
  }
}

void Painter::circle(Vec2 c, float radius, Color color) { ellipse(c, radius, radius, 0, color); }

void Painter::ring(Vec2 c, float radius, float thickness, Color color) {
  const int n = segments_for(radius);
  const float r0 = std::max(0.0f, radius - thickness);
  for (int i = 0; i < n; ++i) {
    const float t0 = 2 * kPi * static_cast<float>(i) / static_cast<float>(n);
    const float t1 = 2 * kPi * static_cast<float>(i + 1) / static_cast<float>(n);
    const Vec2 a{c.x + radius * std::cos(t0), c.y + radius * std::sin(t0)};
    const Vec2 b{c.x + radius * std::cos(t1), c.y + radius * std::sin(t1)};
    const Vec2 a0{c.x + r0 * std::cos(t0), c.y + r0 * std::sin(t0)};
    const Vec2 b0{c.x + r0 * std::cos(t1), c.y + r0 * std::sin(t1)};
    triangle(a, b, b0, color);
    triangle(a, b0, a0, color);
  }
}

void Painter::line(Vec2 a, Vec2 b, float width, Color color) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const float len = std::hypot(dx, dy);
  const float h = width / 2;
  if (len > 1e-4f) {
    const Vec2 n{-dy / len * h, dx / len * h};
    triangle(a + n, b + n, b - n, color);
    triangle(a + n, b - n, a - n, color);
  }
  if (h >= 1.5f) {
    circle(a, h, color);
    circle(b, h, color);
  }
}

void Painter::polyline(const std::vector<Vec2>& points, float width, Color color, bool closed) {
  if (points.empty()) return;
  const float h = width / 2;
  const size_t n = points.size();
  const size_t segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec2 a = points[i], b = points[(i + 1) % n];
    const float dx = b.x - a.x, dy = b.y - a.y;
    const float len = std::hypot(dx, dy);
    if (len < 1e-4f) continue;
    const Vec2 nrm{-dy / len * h, dx / len * h};
    triangle(a + nrm, b + nrm, b - nrm, color);
    triangle(a + nrm, b - nrm, a - nrm, color);
  }
  // Round joins; small discs so that a dense finger trace stays cheap.
  if (h >= 1.5f) {
    const int joins = std::clamp(static_cast<int>(h * 0.8f), 6, 24);
    for (const Vec2& p : points) {
      Vec2 prev{p.x + h, p.y};
      for (int k = 1; k <= joins; ++k) {
        const float t = 2 * kPi * static_cast<float>(k) / static_cast<float>(joins);
        const Vec2 next{p.x + h * std::cos(t), p.y + h * std::sin(t)};
        triangle(p, prev, next, color);
        prev = next;
      }
    }
  }
}

void Painter::image(GLuint texture, const Rect& r, Color tint) {
  if (texture == 0) return;
  use_image(texture);
  const Vec2 a{r.x, r.y}, b{r.x + r.w, r.y}, c{r.x + r.w, r.y + r.h}, d{r.x, r.y + r.h};
  push(a, tint, 0, 1, 2);
  push(b, tint, 1, 1, 2);
  push(c, tint, 1, 0, 2);
  push(a, tint, 0, 1, 2);
  push(c, tint, 1, 0, 2);
  push(d, tint, 0, 0, 2);
}

void Painter::glyph_quad(const Rect& r, float u0, float v0, float u1, float v1, Color color) {
  const Vec2 a{r.x, r.y}, b{r.x + r.w, r.y}, c{r.x + r.w, r.y + r.h}, d{r.x, r.y + r.h};
  push(a, color, u0, v0, 1);
  push(b, color, u1, v0, 1);
  push(c, color, u1, v1, 1);
  push(a, color, u0, v0, 1);
  push(c, color, u1, v1, 1);
  push(d, color, u0, v1, 1);
}

}  // namespace cs::touch_ui
