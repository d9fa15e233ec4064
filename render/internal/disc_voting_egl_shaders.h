// GLSL ES 3.00 sources of the "egl" DiscVoter's programs (render/disc_voting_egl.h): pass 1 draws
// source discs' intermediate images into tiles (after a quad zeroes each new tile), pass 2 adds
// the votes into the accumulators over the roi.
#pragma once

namespace cs::render::egl_voting {

// Pass 1: the triangles of new tiles' source discs, corners already in tile-image pixels
// (GPC / h - origin + tile), with the atlas texel coordinates as attribute.
inline constexpr const char* kIntermediateVertex = R"(#version 300 es
precision highp float;
uniform vec2 u_target_size;
layout(location = 0) in vec2 a_pixel;  // tile-image pixel coordinates
layout(location = 1) in vec2 a_atlas;  // atlas texel coordinates
layout(location = 2) in vec2 a_tile;   // the tile's first pixel
out vec2 v_atlas;
flat out vec2 v_tile;
void main() {
  v_tile = a_tile;
  v_atlas = a_atlas;
  gl_Position = vec4(a_pixel / u_target_size * 2.0 - 1.0, 0.0, 1.0);
}
)";

inline constexpr const char* kIntermediateFragment = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_lab;  // L*a*b* atlas, texel (x, y) = image pixel (x, y)
uniform float u_origin;
uniform float u_h;
uniform float u_reach2;
uniform float u_inv_two_sigma2;
uniform float u_tile_size;
in vec2 v_atlas;
flat in vec2 v_tile;
layout(location = 0) out vec4 o_colour;
// As cs::bilinear_lab: texel centres at +0.5, clamped to the image.
vec3 bilinear_lab(vec2 t) {
  ivec2 size = textureSize(u_lab, 0);
  vec2 p = t - 0.5;
  vec2 f = floor(p);
  vec2 w = p - f;
  int x0 = clamp(int(f.x), 0, size.x - 1), x1 = min(x0 + 1, size.x - 1);
  int y0 = clamp(int(f.y), 0, size.y - 1), y1 = min(y0 + 1, size.y - 1);
  vec3 a = texelFetch(u_lab, ivec2(x0, y0), 0).rgb, b = texelFetch(u_lab, ivec2(x1, y0), 0).rgb;
  vec3 c = texelFetch(u_lab, ivec2(x0, y1), 0).rgb, d = texelFetch(u_lab, ivec2(x1, y1), 0).rgb;
  return (1.0 - w.y) * ((1.0 - w.x) * a + w.x * b) + w.y * ((1.0 - w.x) * c + w.x * d);
}
void main() {
  vec2 p = gl_FragCoord.xy - v_tile;  // pixel centre in the tile: (x + 0.5, y + 0.5)
  if (p.x < 0.0 || p.y < 0.0 || p.x >= u_tile_size || p.y >= u_tile_size) discard;
  vec2 l = vec2(u_origin) + p * u_h;
  float r2 = l.x * l.x + l.y * l.y;
  if (r2 > u_reach2) discard;  // never read: outside the disc
  float w = exp(-r2 * u_inv_two_sigma2);
  o_colour = vec4(bilinear_lab(v_atlas) * w, w);
}
)";

// Before pass 1: one quad per new tile, zeroing it (the tile image is never cleared whole).
inline constexpr const char* kZeroFragment = R"(#version 300 es
precision highp float;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = vec4(0.0); }
)";

// Pass 2: one quad per rectangle of a target disc's texels; per vote (a small texture, by slot +
// offset) the tile and the rotation alpha.
inline constexpr const char* kAccumulateVertex = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_votes;  // per vote: tile x, tile y, cos(alpha), sin(alpha)
uniform int u_votes_width;
uniform int u_vote_offset;
uniform vec2 u_target_size;
layout(location = 0) in ivec4 a_rect;  // roi texels: x, y, width, height
layout(location = 1) in ivec2 a_map;   // the rectangle's first texel in the face map
layout(location = 2) in int a_slot;    // the target disc's slot
flat out ivec2 v_rect;
flat out ivec2 v_map;
flat out vec2 v_tile;
flat out vec2 v_rotation;
void main() {
  int i = a_slot + u_vote_offset;
  vec4 vote = texelFetch(u_votes, ivec2(i % u_votes_width, i / u_votes_width), 0);
  v_tile = vote.xy;
  v_rotation = vote.zw;
  v_rect = a_rect.xy;
  v_map = a_map;
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  vec2 p = vec2(a_rect.xy) + corner * vec2(a_rect.zw);
  gl_Position = vec4(p / u_target_size * 2.0 - 1.0, 0.0, 1.0);
}
)";

inline constexpr const char* kAccumulateFragment = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_tiles;    // pass 1's output: (premultiplied L*a*b*, weight)
uniform highp isampler2D u_map;     // per texel of a disc's rectangle: its face record or -1
uniform highp sampler2D u_records;  // per face: (GPC, roi texel) of corner 0, d GPC / d x, d y
uniform int u_records_width;
uniform float u_origin;
uniform float u_h;
uniform float u_radius2;
uniform int u_tile_size;
flat in ivec2 v_rect;
flat in ivec2 v_map;
flat in vec2 v_tile;
flat in vec2 v_rotation;
layout(location = 0) out vec4 o_colour;  // (w * colour, w)
layout(location = 1) out vec4 o_grad_x;  // w * grad_x
layout(location = 2) out vec4 o_grad_y;  // w * grad_y
// Bilinear read of the tile at local coordinates; zero where a tap leaves the tile (as the CPU).
vec4 sample_tile(vec2 local) {
  vec2 p = (local - vec2(u_origin)) / u_h - 0.5;
  vec2 f = floor(p);
  int x0 = int(f.x), y0 = int(f.y);
  if (x0 < 0 || y0 < 0 || x0 + 1 >= u_tile_size || y0 + 1 >= u_tile_size) return vec4(0.0);
  vec2 t = p - f;
  ivec2 o = ivec2(v_tile) + ivec2(x0, y0);
  vec4 a = texelFetch(u_tiles, o, 0), b = texelFetch(u_tiles, o + ivec2(1, 0), 0);
  vec4 c = texelFetch(u_tiles, o + ivec2(0, 1), 0), d = texelFetch(u_tiles, o + ivec2(1, 1), 0);
  return (1.0 - t.x) * (1.0 - t.y) * a + t.x * (1.0 - t.y) * b + (1.0 - t.x) * t.y * c +
         t.x * t.y * d;
}
void main() {
  int k = texelFetch(u_map, v_map + ivec2(gl_FragCoord.xy) - v_rect, 0).r;
  if (k < 0) discard;  // no target face of this disc here
  int e = 2 * k;
  ivec2 at = ivec2(e % u_records_width, e / u_records_width);
  vec4 corner = texelFetch(u_records, at, 0), taps = texelFetch(u_records, at + ivec2(1, 0), 0);
  // The face's affine map from roi texels to its GPC, at the texel centre.
  vec2 l = corner.xy + taps.xy * (gl_FragCoord.x - corner.z) + taps.zw * (gl_FragCoord.y - corner.w);
  if (dot(l, l) > u_radius2) discard;
  mat2 turn = mat2(v_rotation.x, v_rotation.y, -v_rotation.y, v_rotation.x);  // by alpha
  vec2 local = turn * l;
  vec4 s = sample_tile(local);
  if (s.w < 1e-6) discard;
  vec4 sx = sample_tile(local + turn * taps.xy);
  vec4 sy = sample_tile(local + turn * taps.zw);
  vec3 colour = s.rgb / s.w;
  vec3 gx = sx.w > 1e-6 ? sx.rgb / sx.w - colour : vec3(0.0);
  vec3 gy = sy.w > 1e-6 ? sy.rgb / sy.w - colour : vec3(0.0);
  o_colour = s;
  o_grad_x = vec4(s.w * gx, 0.0);
  o_grad_y = vec4(s.w * gy, 0.0);
}
)";

}  // namespace cs::render::egl_voting
