#include "render/disc_voting_egl.h"

#include "render/gl_resources.h"

#include "pipeline/texture/texel_raster.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace cs::render {

namespace {

// Pass 1: the triangles of new tiles' source discs, corners already in tile-image pixels
// (GPC / h - origin + tile), with the atlas texel coordinates as attribute.
constexpr const char* kIntermediateVertex = R"(#version 300 es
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

constexpr const char* kIntermediateFragment = R"(#version 300 es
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
constexpr const char* kZeroFragment = R"(#version 300 es
precision highp float;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = vec4(0.0); }
)";

// Pass 2: one quad per rectangle of a target disc's texels; per vote (a small texture, by slot +
// offset) the tile and the rotation alpha.
constexpr const char* kAccumulateVertex = R"(#version 300 es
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

constexpr const char* kAccumulateFragment = R"(#version 300 es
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

// Pass 1's vertices: one per (source disc vertex, uv corner) of a new tile.
struct TileVertex {
  float pixel[2];
  float atlas[2];
  float tile[2];
};
// Pass 2's instances: a rectangle of roi texels holding a cluster of one target disc's faces,
// and where its face map lies in the map image.
struct TargetRect {
  std::int32_t roi[4];  // x, y, width, height
  std::int32_t map[2];
  std::int32_t slot;
};
// A target disc's rectangles in the pass-2 instance buffer.
struct TargetRange {
  int slot = 0;
  std::uint32_t first = 0, count = 0;
};
// A run of votes whose tiles are resident together: its new tiles are drawn, then its votes.
struct Round {
  size_t votes_begin = 0, votes_end = 0;
  std::vector<std::pair<const GeodesicDisc*, int>> new_tiles;  // source disc, slot
};

// Distance from the origin to the triangle a, b, c (0 when it holds the origin).
float distance_to_origin(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                         const Eigen::Vector2f& c) {
  auto cross = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q) {
    return p.x() * q.y() - p.y() * q.x();
  };
  const float s0 = cross(b - a, -a), s1 = cross(c - b, -b), s2 = cross(a - c, -c);
  if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return 0;
  auto segment = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q) {
    const Eigen::Vector2f d = q - p;
    const float len2 = d.squaredNorm();
    const float t = len2 > 0 ? std::clamp(-p.dot(d) / len2, 0.0f, 1.0f) : 0.0f;
    return (p + t * d).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

constexpr int kVotesWidth = 1024;    // texels per row of the per-vote texture
constexpr int kRecordsWidth = 1024;  // texels per row of the face records (two per record)

// A float texture read by texelFetch only (nearest, no mipmaps: complete without filtering).
void define_float_texture(GLuint texture, GLenum internal_format, GLenum format, int width,
                          int height, const void* data) {
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal_format), width, height, 0, format,
               GL_FLOAT, data);
}

// Index of the vertex for corner (disc vertex v, uv row) of one disc: each disc vertex keeps the
// vertex of its first uv row; a corner across a uv seam gets a vertex of its own.
class CornerVertices {
 public:
  void reset(size_t disc_vertices) { first_.assign(disc_vertices, {-1, 0}); }
  // Returns the index, or -1 (with `index` the next free one to create) when it is new.
  template <typename Make>
  std::uint32_t find_or_add(int v, int uv_row, std::uint32_t next, Make&& make) {
    auto& [row, index] = first_[static_cast<size_t>(v)];
    if (row == uv_row) return index;
    make();
    if (row < 0) {
      row = uv_row;
      index = next;
    }
    return next;
  }

 private:
  std::vector<std::pair<int, std::uint32_t>> first_;
};

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

const void* byte_offset(size_t bytes) {
  return reinterpret_cast<const void*>(static_cast<std::uintptr_t>(bytes));
}

}  // namespace

struct EglDiscVoter::State {
  std::unique_ptr<EglContext> context;
  EglDiscVoterOptions options;
  GlProgram intermediate, zero, accumulate;
  GlVertexArray tile_vao, target_vao;
  GlBuffer tile_vertices, tile_indices, target_rects;
  GlTexture lab, tiles, vote_data, face_map, face_records;
  GlTexture sums[3];
  GlFramebuffer tile_fbo, sum_fbo, copy_fbo;
  int draw_calls = 0;
  size_t last_new_tiles = 0;

  // What the kept data was derived for (VotingProblem::cache_key and the problem's constants).
  struct Key {
    std::uint64_t cache_key = 0;
    const TexturedMesh* mesh = nullptr;
    const std::vector<std::uint8_t>* target_faces = nullptr;
    cv::Rect roi;
    cv::Size atlas;
    float sigma = 0, texels_per_unit = 0, radius = 0;
    int tile = 0;
    bool operator==(const Key&) const = default;
  } key;
  bool lab_uploaded = false;
  // Intermediate images kept in the tile image: slot per source disc (slot s at tile
  // (s % tiles_x, s / tiles_x)).
  std::unordered_map<const GeodesicDisc*, int> tile_slot;
  std::vector<const GeodesicDisc*> slot_owner;  // per slot
  std::vector<std::uint64_t> slot_used;         // per slot: the last vote that read it
  std::uint64_t vote_serial = 0;
  size_t clock_hand = 0;      // where the search for a slot to recycle goes on
  int tile_layout = 0;        // tile side the slots are laid out for
  int tile_image_height = 0;  // allocated rows (side_limit wide), kept across keys
  // Pass 2's geometry: every target disc seen under the key, uploaded when it grows.
  std::unordered_map<const GeodesicDisc*, TargetRange> target_range;
  std::vector<const GeodesicDisc*> target_discs;  // per slot
  std::vector<TargetRect> target_rect_data;
  bool target_uploaded = false;
  cv::Size sums_size;
  // Scratch kept between votes (fresh allocations of this size cost page faults every vote).
  std::vector<TileVertex> tile_vertex_scratch;
  std::vector<std::uint32_t> tile_index_scratch;
  cv::Mat readback[3];

  void drop_tiles() {
    tile_slot.clear();
    slot_owner.clear();
    slot_used.clear();
    clock_hand = 0;
  }

  void reset(const Key& k) {
    key = k;
    lab_uploaded = false;
    drop_tiles();
    target_range.clear();
    target_discs.clear();
    target_rect_data.clear();
    target_uploaded = false;
  }

  ~State() {
    // Names are deleted in this context; without it current they go with the context.
    if (context && context->make_current()) return;
    for (GlProgram* p : {&intermediate, &zero, &accumulate}) p->release();
    for (GlVertexArray* v : {&tile_vao, &target_vao}) v->release();
    for (GlBuffer* b : {&tile_vertices, &tile_indices, &target_rects}) b->release();
    for (GlTexture* t :
         {&lab, &tiles, &vote_data, &face_map, &face_records, &sums[0], &sums[1], &sums[2]})
      t->release();
    for (GlFramebuffer* f : {&tile_fbo, &sum_fbo, &copy_fbo}) f->release();
  }
};

EglDiscVoter::EglDiscVoter(std::unique_ptr<State> state) : state_(std::move(state)) {}

EglDiscVoter::~EglDiscVoter() = default;

const EglContext& EglDiscVoter::context() const { return *state_->context; }

int EglDiscVoter::last_draw_calls() const { return state_->draw_calls; }

size_t EglDiscVoter::last_new_tiles() const { return state_->last_new_tiles; }

std::unique_ptr<EglDiscVoter> EglDiscVoter::create(std::string& error,
                                                   const EglDiscVoterOptions& options) {
  auto context = EglContext::create(options.context);
  if (!context) {
    error = "egl voting: " + context.error();
    return nullptr;
  }
  const GlCapabilities& caps = (*context)->capabilities();
  if (!caps.color_buffer_float || !caps.float_blend) {
    error = "egl voting: " + (*context)->gl_renderer() + " lacks " +
            (caps.color_buffer_float ? "" : "GL_EXT_color_buffer_float ") +
            (caps.float_blend ? "" : "GL_EXT_float_blend ") +
            "(RGBA32F render targets with additive blending)";
    return nullptr;
  }
  auto state = std::make_unique<State>();
  state->options = options;
  state->context = std::move(*context);
  auto intermediate = link_program(kIntermediateVertex, kIntermediateFragment);
  auto zero = link_program(kIntermediateVertex, kZeroFragment);
  auto accumulate = link_program(kAccumulateVertex, kAccumulateFragment);
  if (!intermediate || !zero || !accumulate) {
    error = "egl voting: " + (!intermediate ? intermediate.error()
                              : !zero       ? zero.error()
                                            : accumulate.error());
    return nullptr;
  }
  state->intermediate = std::move(*intermediate);
  state->zero = std::move(*zero);
  state->accumulate = std::move(*accumulate);
  state->tile_vao = make_vertex_array();
  state->target_vao = make_vertex_array();
  for (GlBuffer* b : {&state->tile_vertices, &state->tile_indices, &state->target_rects})
    *b = make_buffer();
  for (GlTexture* t : {&state->lab, &state->tiles, &state->vote_data, &state->face_map,
                       &state->face_records, &state->sums[0], &state->sums[1], &state->sums[2]})
    *t = make_texture();
  GLuint fbos[3] = {0, 0, 0};
  glGenFramebuffers(3, fbos);
  state->tile_fbo = GlFramebuffer(fbos[0]);
  state->sum_fbo = GlFramebuffer(fbos[1]);
  state->copy_fbo = GlFramebuffer(fbos[2]);
  // Vertex layouts (the element buffers are part of each VAO).
  glBindVertexArray(state->tile_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, state->tile_vertices.get());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, state->tile_indices.get());
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(TileVertex),
                        byte_offset(offsetof(TileVertex, pixel)));
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(TileVertex),
                        byte_offset(offsetof(TileVertex, atlas)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(TileVertex),
                        byte_offset(offsetof(TileVertex, tile)));
  for (GLuint loc : {0u, 1u, 2u}) glEnableVertexAttribArray(loc);
  glBindVertexArray(state->target_vao.get());  // per instance; pointers set per draw
  for (GLuint loc : {0u, 1u, 2u}) {
    glEnableVertexAttribArray(loc);
    glVertexAttribDivisor(loc, 1);
  }
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  if (Status s = check_gl_errors("egl voting: set-up"); !s) {
    error = s.error();
    return nullptr;
  }
  return std::unique_ptr<EglDiscVoter>(new EglDiscVoter(std::move(state)));
}

bool EglDiscVoter::vote(const VotingProblem& problem, VoteResult& result, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "egl voting: " + why;
    state_->reset({});  // nothing kept from a failed vote
    return false;
  };
  if (!problem.mesh || problem.lab.type() != CV_32FC3 || !problem.target_faces ||
      problem.roi.area() <= 0 || problem.texels_per_unit <= 0 || problem.sigma <= 0) {
    return fail("incomplete problem");
  }
  State& s = *state_;
  s.draw_calls = 0;
  s.last_new_tiles = 0;
  if (Status st = s.context->make_current(); !st) return fail(st.error());
  const GlCapabilities& caps = s.context->capabilities();
  const TexturedMesh& mesh = *problem.mesh;
  const std::vector<std::uint8_t>& target_faces = *problem.target_faces;
  const int W = problem.lab.cols, H = problem.lab.rows;
  const cv::Rect roi = problem.roi;
  if (roi.width > caps.max_texture_size || roi.height > caps.max_texture_size ||
      W > caps.max_texture_size || H > caps.max_texture_size) {
    return fail("atlas or roi larger than GL_MAX_TEXTURE_SIZE");
  }

  // Every vote's discs have the radius of the scale (the CPU sizes each intermediate image by its
  // target disc's radius; they agree).
  const float h = 1.0f / problem.texels_per_unit;
  double radius_max = 0;
  for (const VoteDisc& vd : problem.discs) {
    if (!vd.source || !vd.target) return fail("a vote without its discs");
    radius_max = std::max(radius_max, vd.target->radius);
  }
  const float radius = static_cast<float>(radius_max);
  const float reach = radius + 4 * h;  // the CPU writes intermediate pixels this far out
  const int tile = static_cast<int>(std::ceil(2 * radius / h)) + 2;
  const int side_limit = std::min(s.options.max_tile_image_size, caps.max_texture_size);
  if (tile > side_limit) return fail("a disc's intermediate image exceeds the tile image");
  const int tiles_x = side_limit / tile;
  const int tile_rows_max = side_limit / tile;
  const size_t capacity = static_cast<size_t>(tiles_x) * static_cast<size_t>(tile_rows_max);
  const int tile_w = side_limit;  // the tile image's width
  const float origin = -0.5f * static_cast<float>(tile) * h;

  // Kept data is valid for the same key and constants; key 0 keeps nothing.
  const State::Key key{problem.cache_key,
                       problem.mesh,
                       problem.target_faces,
                       roi,
                       {W, H},
                       problem.sigma,
                       problem.texels_per_unit,
                       radius,
                       tile};
  if (key.cache_key == 0 || !(key == s.key)) s.reset(key);

  // Pass 2's geometry, rebuilt when a problem brings target discs not seen under this key: per
  // target disc, its target faces within the radius (faces wholly beyond it vote on no texel),
  // clustered into rectangles of roi texels; a face map per rectangle (the face record whose
  // triangle holds each texel centre, or -1) packed in shelves into one integer image; per face
  // record the affine map from roi texels to the GPC.
  std::vector<std::int32_t> face_map;
  std::vector<float> face_records;
  int map_width = 0, map_height = 0;
  {
    bool grew = false;
    for (const VoteDisc& vd : problem.discs) {
      if (s.target_range.count(vd.target)) continue;
      grew = true;
      s.target_range.emplace(vd.target, TargetRange{static_cast<int>(s.target_discs.size()), 0, 0});
      s.target_discs.push_back(vd.target);
    }
    if (grew) {
      s.target_uploaded = false;
      s.target_rect_data.clear();
      map_width = std::min(4096, caps.max_texture_size);
      struct Face {
        Eigen::Vector2f t[3];
        cv::Rect box;  // texels whose centres its triangle may hold
        int record = 0;
      };
      std::vector<Face> faces;
      std::vector<cv::Rect> clusters;
      std::vector<std::pair<size_t, size_t>> disc_faces(s.target_discs.size());  // range in faces
      std::vector<std::pair<size_t, size_t>> disc_clusters(s.target_discs.size());
      const Eigen::Vector2f roi_origin(static_cast<float>(roi.x), static_cast<float>(roi.y));
      int shelf_x = 0, shelf_y = 0, shelf_h = 0;
      for (size_t slot = 0; slot < s.target_discs.size(); ++slot) {
        const GeodesicDisc& dst = *s.target_discs[slot];
        disc_faces[slot].first = faces.size();
        for (size_t fi = 0; fi < dst.faces.size(); ++fi) {
          const int face = dst.face_ids[fi];
          if (face < 0 || static_cast<size_t>(face) >= target_faces.size() || !target_faces[face])
            continue;
          const Eigen::Vector3i& f = dst.faces[fi];
          const Eigen::Vector2f x0 = dst.coords[f[0]], x1 = dst.coords[f[1]], x2 = dst.coords[f[2]];
          if (distance_to_origin(x0, x1, x2) > radius * 1.001f) continue;
          Face out;
          for (int k = 0; k < 3; ++k)
            out.t[k] = texel_of(mesh, mesh.face_uv(face, k), W, H) - roi_origin;
          const Eigen::Vector2f &t0 = out.t[0], &t1 = out.t[1], &t2 = out.t[2];
          const TexelBounds bounds = texel_bounds(t0, t1, t2, 0, 0, roi.width, roi.height);
          if (bounds.empty()) continue;
          const float det = texel_triangle_det(t0, t1, t2);
          out.box =
              cv::Rect(bounds.x0, bounds.y0, bounds.x1 - bounds.x0 + 1, bounds.y1 - bounds.y0 + 1);
          // Record: GPC and roi texel of corner 0, then the GPC's derivatives along +x, +y.
          const Eigen::Vector2f dx =
              ((x1 - x0) * (t2.y() - t0.y()) - (x2 - x0) * (t1.y() - t0.y())) / det;
          const Eigen::Vector2f dy =
              ((x2 - x0) * (t1.x() - t0.x()) - (x1 - x0) * (t2.x() - t0.x())) / det;
          out.record = static_cast<int>(face_records.size() / 8);
          face_records.insert(face_records.end(),
                              {x0.x(), x0.y(), t0.x(), t0.y(), dx.x(), dx.y(), dy.x(), dy.y()});
          faces.push_back(out);
        }
        disc_faces[slot].second = faces.size();
        // Clusters: face boxes joined while they overlap (faces in far-apart charts stay apart).
        disc_clusters[slot].first = clusters.size();
        for (size_t i = disc_faces[slot].first; i < disc_faces[slot].second; ++i) {
          cv::Rect box = faces[i].box;
          for (bool merged = true; merged;) {
            merged = false;
            for (size_t c = disc_clusters[slot].first; c < clusters.size(); ++c) {
              if ((clusters[c] & box).area() == 0) continue;
              box |= clusters[c];
              clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(c));
              merged = true;
              break;
            }
          }
          clusters.push_back(box);
        }
        disc_clusters[slot].second = clusters.size();
        TargetRange& range = s.target_range.at(s.target_discs[slot]);
        range.first = static_cast<std::uint32_t>(s.target_rect_data.size());
        for (size_t c = disc_clusters[slot].first; c < disc_clusters[slot].second; ++c) {
          const cv::Rect& r = clusters[c];
          if (r.width > map_width) return fail("a target disc wider than the face map");
          if (shelf_x + r.width > map_width) {
            shelf_y += shelf_h;
            shelf_x = 0;
            shelf_h = 0;
          }
          s.target_rect_data.push_back(
              {{r.x, r.y, r.width, r.height}, {shelf_x, shelf_y}, static_cast<std::int32_t>(slot)});
          shelf_x += r.width;
          shelf_h = std::max(shelf_h, r.height);
        }
        range.count = static_cast<std::uint32_t>(s.target_rect_data.size()) - range.first;
      }
      map_height = std::max(1, shelf_y + shelf_h);
      if (map_height > caps.max_texture_size)
        return fail("the target discs' face map is too large");
      face_map.assign(static_cast<size_t>(map_width) * static_cast<size_t>(map_height), -1);
      // Each face writes the texel centres inside its triangle (the CPU's inclusive test) into
      // its cluster's map; on an edge two faces share, the later one.
      for (size_t slot = 0; slot < s.target_discs.size(); ++slot) {
        const TargetRange& range = s.target_range.at(s.target_discs[slot]);
        for (size_t i = disc_faces[slot].first; i < disc_faces[slot].second; ++i) {
          const Face& f = faces[i];
          const TargetRect* rect = nullptr;
          for (std::uint32_t c = range.first; c < range.first + range.count && !rect; ++c) {
            const TargetRect& r = s.target_rect_data[c];
            if ((cv::Rect(r.roi[0], r.roi[1], r.roi[2], r.roi[3]) & f.box) == f.box) rect = &r;
          }
          if (!rect) continue;  // not reached: every box lies in its cluster
          const TexelBounds box{f.box.x, f.box.y, f.box.x + f.box.width - 1,
                                f.box.y + f.box.height - 1};
          rasterise_texels(f.t[0], f.t[1], f.t[2], box, [&](int x, int y, float, float, float) {
            const size_t mx = static_cast<size_t>(rect->map[0] + x - rect->roi[0]),
                         my = static_cast<size_t>(rect->map[1] + y - rect->roi[1]);
            face_map[my * static_cast<size_t>(map_width) + mx] = f.record;
          });
        }
      }
    }
  }

  // Rounds: runs of votes whose source discs' tiles fit the tile image together. A vote whose
  // source disc has no tile gets a free slot, or else the slot of a tile that no vote of this
  // call has read so far, or else a new slot (the image grows); when the image is full the cache
  // starts again after the votes so far. Per vote: its tile and rotation.
  if (s.tile_layout != tile) {  // another scale's layout: nothing to keep
    s.drop_tiles();
    s.tile_layout = tile;
  }
  const std::uint64_t serial = ++s.vote_serial;
  const size_t allocated = static_cast<size_t>(s.tile_image_height / tile) * tiles_x;
  const size_t kept_slots = s.slot_owner.size();  // tiles from earlier votes
  size_t most_slots = kept_slots;
  std::vector<Round> rounds(1);
  std::vector<float> vote_data(std::max<size_t>(problem.discs.size(), 1) * 4, 0.0f);
  for (size_t i = 0; i < problem.discs.size(); ++i) {
    const VoteDisc& vd = problem.discs[i];
    auto it = s.tile_slot.find(vd.source);
    if (it == s.tile_slot.end()) {
      int slot = -1;
      if (s.slot_owner.size() >= allocated) {  // recycle a tile this call has not read
        for (size_t step = 0; step < s.slot_owner.size() && slot < 0; ++step) {
          const size_t k = s.clock_hand;
          s.clock_hand = (s.clock_hand + 1) % s.slot_owner.size();
          if (s.slot_used[k] < serial) slot = static_cast<int>(k);
        }
        if (slot >= 0) s.tile_slot.erase(s.slot_owner[static_cast<size_t>(slot)]);
      }
      if (slot < 0 && s.slot_owner.size() == capacity) {  // full: a new round, the cache anew
        rounds.back().votes_end = i;
        rounds.push_back({i, i, {}});
        s.drop_tiles();
      }
      if (slot < 0) {
        slot = static_cast<int>(s.slot_owner.size());
        s.slot_owner.push_back(vd.source);
        s.slot_used.push_back(serial);
      }
      s.slot_owner[static_cast<size_t>(slot)] = vd.source;
      it = s.tile_slot.emplace(vd.source, slot).first;
      rounds.back().new_tiles.emplace_back(vd.source, slot);
      ++s.last_new_tiles;
      most_slots = std::max(most_slots, s.slot_owner.size());
    }
    s.slot_used[static_cast<size_t>(it->second)] = serial;
    vote_data[4 * i + 0] = static_cast<float>((it->second % tiles_x) * tile);
    vote_data[4 * i + 1] = static_cast<float>((it->second / tiles_x) * tile);
    vote_data[4 * i + 2] = std::cos(vd.rotation);
    vote_data[4 * i + 3] = std::sin(vd.rotation);
  }
  rounds.back().votes_end = problem.discs.size();

  // Accumulators: three RGBA32F targets over the roi, cleared to zero.
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);  // the tiles may be a render target below
  glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
  if (s.sums_size != roi.size()) {
    for (int k = 0; k < 3; ++k) {
      define_float_texture(s.sums[k].get(), GL_RGBA32F, GL_RGBA, roi.width, roi.height, nullptr);
      glFramebufferTexture2D(GL_FRAMEBUFFER, static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + k),
                             GL_TEXTURE_2D, s.sums[k].get(), 0);
    }
    s.sums_size = roi.size();
  }
  const GLenum draw_buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, draw_buffers);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return fail("the RGBA32F accumulators are not a complete framebuffer");
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(0, 0, 0, 0);
  glViewport(0, 0, roi.width, roi.height);
  glClear(GL_COLOR_BUFFER_BIT);

  if (!problem.discs.empty()) {
    // Inputs: the atlas (rows as the image's; RGBA32F, llvmpipe's fast path), once per key: the
    // source texels do not change under one.
    if (!s.lab_uploaded) {
      cv::Mat lab;
      cv::cvtColor(problem.lab, lab, cv::COLOR_BGR2BGRA);  // channel order kept, a 4th appended
      define_float_texture(s.lab.get(), GL_RGBA32F, GL_RGBA, W, H, lab.data);
      s.lab_uploaded = true;
    }
    if (!s.target_uploaded) {
      glBindTexture(GL_TEXTURE_2D, s.face_map.get());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_R32I, map_width, map_height, 0, GL_RED_INTEGER, GL_INT,
                   face_map.data());
      const int record_rows =
          static_cast<int>((face_records.size() / 4 + kRecordsWidth - 1) / kRecordsWidth);
      face_records.resize(static_cast<size_t>(std::max(record_rows, 1)) * kRecordsWidth * 4, 0.0f);
      define_float_texture(s.face_records.get(), GL_RGBA32F, GL_RGBA, kRecordsWidth,
                           std::max(record_rows, 1), face_records.data());
      glBindBuffer(GL_ARRAY_BUFFER, s.target_rects.get());
      glBufferData(GL_ARRAY_BUFFER,
                   static_cast<GLsizeiptr>(s.target_rect_data.size() * sizeof(TargetRect)),
                   s.target_rect_data.data(), GL_STATIC_DRAW);
      glBindBuffer(GL_ARRAY_BUFFER, 0);
      s.target_uploaded = true;
    }
    const int vote_rows = static_cast<int>((problem.discs.size() + kVotesWidth - 1) / kVotesWidth);
    vote_data.resize(static_cast<size_t>(vote_rows) * kVotesWidth * 4, 0.0f);
    define_float_texture(s.vote_data.get(), GL_RGBA32F, GL_RGBA, kVotesWidth, vote_rows,
                         vote_data.data());

    // The tile image: side_limit wide, as many rows of tiles as the slots need and a quarter
    // more, grown with the kept tiles copied over, kept for later keys (new tiles are zeroed by a
    // quad each: it is never cleared).
    const int rows_needed = static_cast<int>((most_slots + tiles_x - 1) / tiles_x);
    if (s.tile_image_height < rows_needed * tile) {
      const int height = std::min(side_limit, (rows_needed + rows_needed / 4 + 1) * tile);
      GlTexture grown = make_texture();
      define_float_texture(grown.get(), GL_RGBA32F, GL_RGBA, tile_w, height, nullptr);
      if (s.tile_image_height > 0 && kept_slots > 0) {
        const int kept_h = static_cast<int>((kept_slots + tiles_x - 1) / tiles_x) * tile;
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.copy_fbo.get());
        glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                               grown.get(), 0);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, s.tile_fbo.get());
        glBlitFramebuffer(0, 0, tile_w, kept_h, 0, 0, tile_w, kept_h, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
        glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, 0, 0);
      }
      s.tiles = std::move(grown);
      s.tile_image_height = height;
      glBindFramebuffer(GL_FRAMEBUFFER, s.tile_fbo.get());
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, s.tiles.get(), 0);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return fail("the RGBA32F tile image is not a complete framebuffer");
    }
    const int tile_h = s.tile_image_height;

    const float inv_two_sigma2 = 1.0f / (2.0f * problem.sigma * problem.sigma);
    const GLuint p0 = s.zero.get(), p1 = s.intermediate.get(), p2 = s.accumulate.get();
    glUseProgram(p0);
    glUniform2f(uniform(p0, "u_target_size"), static_cast<float>(tile_w),
                static_cast<float>(tile_h));
    glUseProgram(p1);
    glUniform1i(uniform(p1, "u_lab"), 0);
    glUniform1f(uniform(p1, "u_origin"), origin);
    glUniform1f(uniform(p1, "u_h"), h);
    glUniform2f(uniform(p1, "u_target_size"), static_cast<float>(tile_w),
                static_cast<float>(tile_h));
    glUniform1f(uniform(p1, "u_reach2"), reach * reach);
    glUniform1f(uniform(p1, "u_inv_two_sigma2"), inv_two_sigma2);
    glUniform1f(uniform(p1, "u_tile_size"), static_cast<float>(tile));
    glUseProgram(p2);
    glUniform1i(uniform(p2, "u_votes"), 2);
    glUniform1i(uniform(p2, "u_tiles"), 1);
    glUniform1i(uniform(p2, "u_votes_width"), kVotesWidth);
    glUniform2f(uniform(p2, "u_target_size"), static_cast<float>(roi.width),
                static_cast<float>(roi.height));
    glUniform1f(uniform(p2, "u_origin"), origin);
    glUniform1f(uniform(p2, "u_h"), h);
    glUniform1f(uniform(p2, "u_radius2"), radius * radius);
    glUniform1i(uniform(p2, "u_map"), 3);
    glUniform1i(uniform(p2, "u_records"), 4);
    glUniform1i(uniform(p2, "u_records_width"), kRecordsWidth);
    glUniform1i(uniform(p2, "u_tile_size"), tile);
    const GLint vote_offset = uniform(p2, "u_vote_offset");

    std::vector<TileVertex>& tile_vertex_data = s.tile_vertex_scratch;
    std::vector<std::uint32_t>& tile_index_data = s.tile_index_scratch;
    CornerVertices corners;
    for (const Round& round : rounds) {
      // Pass 1: the round's new intermediate images, overwritten in primitive order as the CPU
      // does, faces wholly beyond `reach` left out (they write no pixel).
      glBindFramebuffer(GL_FRAMEBUFFER, s.tile_fbo.get());
      glViewport(0, 0, tile_w, tile_h);
      glDisable(GL_BLEND);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, 0);
      tile_vertex_data.clear();
      tile_index_data.clear();
      for (const auto& [src_ptr, slot] : round.new_tiles) {
        const float tx = static_cast<float>((slot % tiles_x) * tile),
                    ty = static_cast<float>((slot / tiles_x) * tile), e = static_cast<float>(tile);
        const auto q = static_cast<std::uint32_t>(tile_vertex_data.size());
        for (const auto& [x, y] : {std::pair{0.0f, 0.0f}, {e, 0.0f}, {0.0f, e}, {e, e}})
          tile_vertex_data.push_back({{tx + x, ty + y}, {0, 0}, {tx, ty}});
        tile_index_data.insert(tile_index_data.end(), {q, q + 1, q + 2, q + 2, q + 1, q + 3});
      }
      const size_t zero_indices = tile_index_data.size();
      for (const auto& [src_ptr, slot] : round.new_tiles) {
        const GeodesicDisc& src = *src_ptr;
        const float tx = static_cast<float>((slot % tiles_x) * tile),
                    ty = static_cast<float>((slot / tiles_x) * tile);
        corners.reset(src.coords.size());
        for (size_t fi = 0; fi < src.faces.size(); ++fi) {
          const Eigen::Vector3i& f = src.faces[fi];
          if (distance_to_origin(src.coords[f[0]], src.coords[f[1]], src.coords[f[2]]) > reach)
            continue;
          const int face = src.face_ids[fi];
          if (target_faces[static_cast<size_t>(face)]) continue;  // source texels only, as the CPU
          for (int k = 0; k < 3; ++k) {
            const int uv_row = mesh.face_uv(face, k);
            const auto next = static_cast<std::uint32_t>(tile_vertex_data.size());
            tile_index_data.push_back(corners.find_or_add(f[k], uv_row, next, [&] {
              const Eigen::Vector2f p = (src.coords[f[k]] - Eigen::Vector2f(origin, origin)) / h;
              const Eigen::Vector2f t = texel_of(mesh, uv_row, W, H);
              tile_vertex_data.push_back({{tx + p.x(), ty + p.y()}, {t.x(), t.y()}, {tx, ty}});
            }));
          }
        }
      }
      if (!tile_index_data.empty()) {
        glUseProgram(p1);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, s.lab.get());
        glBindVertexArray(s.tile_vao.get());
        glBindBuffer(GL_ARRAY_BUFFER, s.tile_vertices.get());
        glBufferData(GL_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(tile_vertex_data.size() * sizeof(TileVertex)),
                     tile_vertex_data.data(), GL_STREAM_DRAW);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(tile_index_data.size() * sizeof(std::uint32_t)),
                     tile_index_data.data(), GL_STREAM_DRAW);
        glUseProgram(p0);
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(zero_indices), GL_UNSIGNED_INT, nullptr);
        glUseProgram(p1);
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(tile_index_data.size() - zero_indices),
                       GL_UNSIGNED_INT, byte_offset(zero_indices * sizeof(std::uint32_t)));
        s.draw_calls += 2;
      }
      // Pass 2: the round's votes, accumulated into the roi by additive blending in vote order;
      // one draw per run of votes whose target discs are consecutive in the geometry.
      glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
      glViewport(0, 0, roi.width, roi.height);
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE, GL_ONE);
      glUseProgram(p2);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, s.tiles.get());
      glActiveTexture(GL_TEXTURE2);
      glBindTexture(GL_TEXTURE_2D, s.vote_data.get());
      glActiveTexture(GL_TEXTURE3);
      glBindTexture(GL_TEXTURE_2D, s.face_map.get());
      glActiveTexture(GL_TEXTURE4);
      glBindTexture(GL_TEXTURE_2D, s.face_records.get());
      glBindVertexArray(s.target_vao.get());
      glBindBuffer(GL_ARRAY_BUFFER, s.target_rects.get());
      for (size_t i = round.votes_begin; i < round.votes_end;) {
        const TargetRange& first = s.target_range.at(problem.discs[i].target);
        std::uint32_t count = first.count;
        size_t j = i + 1;
        for (; j < round.votes_end; ++j) {
          const TargetRange& next = s.target_range.at(problem.discs[j].target);
          if (next.slot != first.slot + static_cast<int>(j - i)) break;
          count += next.count;
        }
        if (count > 0) {
          // No base instance in GLES 3.0: the run's first rectangle by the pointers' offsets.
          const size_t at = first.first * sizeof(TargetRect);
          glVertexAttribIPointer(0, 4, GL_INT, sizeof(TargetRect),
                                 byte_offset(at + offsetof(TargetRect, roi)));
          glVertexAttribIPointer(1, 2, GL_INT, sizeof(TargetRect),
                                 byte_offset(at + offsetof(TargetRect, map)));
          glVertexAttribIPointer(2, 1, GL_INT, sizeof(TargetRect),
                                 byte_offset(at + offsetof(TargetRect, slot)));
          glUniform1i(vote_offset, static_cast<GLint>(i) - first.slot);
          glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(count));
          ++s.draw_calls;
        }
        i = j;
      }
      glBindVertexArray(0);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, 0);  // the tiles are a render target again next round
      glActiveTexture(GL_TEXTURE0);
    }
    glDisable(GL_BLEND);
  }

  // Read the sums back (GL row y = roi row y: no flip) and divide by the weight.
  glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  cv::Mat* sums = s.readback;
  for (int k = 0; k < 3; ++k) {
    sums[k].create(roi.size(), CV_32FC4);
    glReadBuffer(static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + k));
    glReadPixels(0, 0, roi.width, roi.height, GL_RGBA, GL_FLOAT, sums[k].data);
  }
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (Status st = check_gl_errors("egl voting"); !st) return fail(st.error());

  result.colour.create(roi.size(), CV_32FC3);
  result.grad_x.create(roi.size(), CV_32FC3);
  result.grad_y.create(roi.size(), CV_32FC3);
  result.weight.create(roi.size(), CV_32F);
  for (int y = 0; y < roi.height; ++y) {
    const auto* c = sums[0].ptr<cv::Vec4f>(y);
    const auto* gx = sums[1].ptr<cv::Vec4f>(y);
    const auto* gy = sums[2].ptr<cv::Vec4f>(y);
    auto* oc = result.colour.ptr<cv::Vec3f>(y);
    auto* ox = result.grad_x.ptr<cv::Vec3f>(y);
    auto* oy = result.grad_y.ptr<cv::Vec3f>(y);
    auto* ow = result.weight.ptr<float>(y);
    for (int x = 0; x < roi.width; ++x) {
      const float w = c[x][3];
      ow[x] = w;
      for (int k = 0; k < 3; ++k) {  // zeros where nothing voted, as the CPU
        oc[x][k] = w > 0 ? c[x][k] / w : 0.0f;
        ox[x][k] = w > 0 ? gx[x][k] / w : 0.0f;
        oy[x][k] = w > 0 ? gy[x][k] / w : 0.0f;
      }
    }
  }
  return true;
}

}  // namespace cs::render
