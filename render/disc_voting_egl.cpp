#include "render/disc_voting_egl.h"

#include "render/gl_resources.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

namespace cs::render {

namespace {

// Pass 1: one instance per vote; its source disc's triangles, GPC turned by -alpha, land in the
// vote's tile. Corners come from a texture (x, y = GPC, z, w = atlas texel coordinates).
constexpr const char* kIntermediateVertex = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_geometry;
uniform int u_geometry_width;
uniform float u_origin;
uniform float u_h;
uniform vec2 u_target_size;
layout(location = 0) in ivec2 a_triangles;  // first corner, triangle count
layout(location = 1) in vec2 a_rotation;    // cos(alpha), sin(alpha)
layout(location = 2) in vec2 a_tile;        // tile's first pixel
out vec2 v_atlas;
flat out vec2 v_tile;
void main() {
  v_tile = a_tile;
  v_atlas = vec2(0.0);
  if (gl_VertexID / 3 >= a_triangles.y) {  // past this disc's triangles: clipped away
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  int i = a_triangles.x + gl_VertexID;
  vec4 g = texelFetch(u_geometry, ivec2(i % u_geometry_width, i / u_geometry_width), 0);
  float c = a_rotation.x, s = a_rotation.y;
  vec2 turned = (vec2(c * g.x + s * g.y, -s * g.x + c * g.y) - vec2(u_origin)) / u_h;
  gl_Position = vec4((a_tile + turned) / u_target_size * 2.0 - 1.0, 0.0, 1.0);
  v_atlas = g.zw;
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

// Pass 2: one instance per vote; its target disc's target faces in roi texels, with the GPC as
// attribute and the per-face affine derivative of the GPC along +x/+y texels (the gradient taps).
constexpr const char* kAccumulateVertex = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_geometry;
uniform int u_geometry_width;
uniform vec2 u_target_size;
layout(location = 0) in ivec2 a_triangles;
layout(location = 2) in vec2 a_tile;
out vec2 v_local;
flat out vec2 v_dx;
flat out vec2 v_dy;
flat out vec2 v_tile;
vec4 corner(int i) {
  return texelFetch(u_geometry, ivec2(i % u_geometry_width, i / u_geometry_width), 0);
}
void main() {
  v_tile = a_tile;
  v_local = vec2(0.0);
  v_dx = vec2(0.0);
  v_dy = vec2(0.0);
  gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
  int tri = gl_VertexID / 3;
  if (tri >= a_triangles.y) return;
  int first = a_triangles.x + 3 * tri;
  vec4 c0 = corner(first), c1 = corner(first + 1), c2 = corner(first + 2);
  vec2 t0 = c0.zw, t1 = c1.zw, t2 = c2.zw;
  float det = (t1.x - t0.x) * (t2.y - t0.y) - (t2.x - t0.x) * (t1.y - t0.y);
  if (abs(det) < 1e-12) return;
  vec2 x0 = c0.xy, x1 = c1.xy, x2 = c2.xy;
  v_dx = ((x1 - x0) * (t2.y - t0.y) - (x2 - x0) * (t1.y - t0.y)) / det;
  v_dy = ((x2 - x0) * (t1.x - t0.x) - (x1 - x0) * (t2.x - t0.x)) / det;
  vec4 me = corner(first + gl_VertexID % 3);
  v_local = me.xy;
  gl_Position = vec4(me.zw / u_target_size * 2.0 - 1.0, 0.0, 1.0);
}
)";

constexpr const char* kAccumulateFragment = R"(#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D u_tiles;  // pass 1's output: (premultiplied L*a*b*, weight)
uniform float u_origin;
uniform float u_h;
uniform float u_radius;
uniform int u_tile_size;
in vec2 v_local;
flat in vec2 v_dx;
flat in vec2 v_dy;
flat in vec2 v_tile;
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
  if (length(v_local) > u_radius) discard;
  vec4 s = sample_tile(v_local);
  if (s.w < 1e-6) discard;
  vec4 sx = sample_tile(v_local + v_dx);
  vec4 sy = sample_tile(v_local + v_dy);
  vec3 colour = s.rgb / s.w;
  vec3 gx = sx.w > 1e-6 ? sx.rgb / sx.w - colour : vec3(0.0);
  vec3 gy = sy.w > 1e-6 ? sy.rgb / sy.w - colour : vec3(0.0);
  o_colour = s;
  o_grad_x = vec4(s.w * gx, 0.0);
  o_grad_y = vec4(s.w * gy, 0.0);
}
)";

// Pass 1's instances: one intermediate image (tile) each.
struct TileInstance {
  std::int32_t source_first = 0, source_count = 0;  // corners in the source texture
  float cos_alpha = 1, sin_alpha = 0;
  float tile_x = 0, tile_y = 0;
};
// Pass 2's instances: one vote each, reading its tile.
struct VoteInstance {
  std::int32_t target_first = 0, target_count = 0;  // corners in the target texture
  float tile_x = 0, tile_y = 0;
};
// A run of votes whose tiles fit one tile image.
struct Batch {
  size_t tiles_begin = 0, tiles_end = 0, votes_begin = 0, votes_end = 0;
  int max_source = 0, max_target = 0;  // triangles per instance, the longest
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

constexpr int kGeometryWidth = 1024;  // texels per row of the corner textures

Eigen::Vector2f texel_of(const TexturedMesh& mesh, int uv_row, int width, int height) {
  return {static_cast<float>(mesh.uv(uv_row, 0) * width),
          static_cast<float>((1.0 - mesh.uv(uv_row, 1)) * height)};
}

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

// Corners (x, y, z, w) padded to whole rows of kGeometryWidth.
void upload_corners(GLuint texture, std::vector<float>& corners) {
  const size_t count = std::max<size_t>(corners.size() / 4, 1);
  const size_t rows = (count + kGeometryWidth - 1) / kGeometryWidth;
  corners.resize(rows * kGeometryWidth * 4, 0.0f);
  define_float_texture(texture, GL_RGBA32F, GL_RGBA, kGeometryWidth, static_cast<int>(rows),
                       corners.data());
}

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

}  // namespace

struct EglDiscVoter::State {
  std::unique_ptr<EglContext> context;
  EglDiscVoterOptions options;
  GlProgram intermediate, accumulate;
  GlVertexArray vao;
  GlBuffer tile_instances, vote_instances;
  GlTexture lab, source_corners, target_corners, tiles;
  GlTexture sums[3];
  GlFramebuffer tile_fbo, sum_fbo;
  int draw_calls = 0;

  ~State() {
    // Names are deleted in this context; without it current they go with the context.
    if (context && context->make_current()) return;
    for (GlProgram* p : {&intermediate, &accumulate}) p->release();
    vao.release();
    tile_instances.release();
    vote_instances.release();
    for (GlTexture* t :
         {&lab, &source_corners, &target_corners, &tiles, &sums[0], &sums[1], &sums[2]})
      t->release();
    tile_fbo.release();
    sum_fbo.release();
  }
};

EglDiscVoter::EglDiscVoter(std::unique_ptr<State> state) : state_(std::move(state)) {}

EglDiscVoter::~EglDiscVoter() = default;

const EglContext& EglDiscVoter::context() const { return *state_->context; }

int EglDiscVoter::last_draw_calls() const { return state_->draw_calls; }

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
  auto accumulate = link_program(kAccumulateVertex, kAccumulateFragment);
  if (!intermediate || !accumulate) {
    error = "egl voting: " + (intermediate ? accumulate.error() : intermediate.error());
    return nullptr;
  }
  state->intermediate = std::move(*intermediate);
  state->accumulate = std::move(*accumulate);
  state->vao = make_vertex_array();
  state->tile_instances = make_buffer();
  state->vote_instances = make_buffer();
  for (GlTexture* t : {&state->lab, &state->source_corners, &state->target_corners, &state->tiles,
                       &state->sums[0], &state->sums[1], &state->sums[2]})
    *t = make_texture();
  GLuint fbos[2] = {0, 0};
  glGenFramebuffers(2, fbos);
  state->tile_fbo = GlFramebuffer(fbos[0]);
  state->sum_fbo = GlFramebuffer(fbos[1]);
  if (Status s = check_gl_errors("egl voting: set-up"); !s) {
    error = s.error();
    return nullptr;
  }
  return std::unique_ptr<EglDiscVoter>(new EglDiscVoter(std::move(state)));
}

bool EglDiscVoter::vote(const VotingProblem& problem, VoteResult& result, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "egl voting: " + why;
    return false;
  };
  if (!problem.mesh || problem.lab.type() != CV_32FC3 || !problem.target_faces ||
      problem.roi.area() <= 0 || problem.texels_per_unit <= 0 || problem.sigma <= 0) {
    return fail("incomplete problem");
  }
  State& s = *state_;
  s.draw_calls = 0;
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
  const int per_batch = tiles_x * (side_limit / tile);

  // Geometry: corners of each distinct source disc (GPC, atlas texel), without the faces that lie
  // wholly beyond `reach` (they write no intermediate pixel), and of each vote's target faces
  // (GPC, roi texel).
  std::vector<float> source_corners, target_corners;
  std::unordered_map<const GeodesicDisc*, std::pair<int, int>> source_range;
  auto pack_source = [&](const GeodesicDisc& src) {
    const int first = static_cast<int>(source_corners.size() / 4);
    int count = 0;
    for (size_t fi = 0; fi < src.faces.size(); ++fi) {
      const Eigen::Vector2f x[3] = {src.coords[src.faces[fi][0]], src.coords[src.faces[fi][1]],
                                    src.coords[src.faces[fi][2]]};
      if (distance_to_origin(x[0], x[1], x[2]) > reach) continue;
      const int face = src.face_ids[fi];
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2f t = texel_of(mesh, mesh.face_uv(face, k), W, H);
        source_corners.insert(source_corners.end(), {x[k].x(), x[k].y(), t.x(), t.y()});
      }
      ++count;
    }
    return std::pair{first, count};
  };
  // An intermediate image depends on the source disc and the rotation only (rotations are
  // multiples of 2 pi / n): votes that share both share a tile. Batches are runs of votes, in
  // order, whose tiles fit one tile image.
  std::vector<TileInstance> tiles;
  std::vector<VoteInstance> votes(problem.discs.size());
  std::vector<Batch> batches;
  std::map<std::pair<const GeodesicDisc*, float>, int> slot_of;
  Batch batch;
  for (size_t i = 0; i < problem.discs.size(); ++i) {
    const VoteDisc& vd = problem.discs[i];
    const auto key = std::pair{vd.source, vd.rotation};
    auto slot = slot_of.find(key);
    if (slot == slot_of.end()) {
      if (static_cast<int>(slot_of.size()) == per_batch) {
        batch.tiles_end = tiles.size();
        batch.votes_end = i;
        batches.push_back(batch);
        batch = Batch{tiles.size(), tiles.size(), i, i, 0, 0};
        slot_of.clear();
      }
      auto range = source_range.find(vd.source);
      if (range == source_range.end())
        range = source_range.emplace(vd.source, pack_source(*vd.source)).first;
      const int n_slot = static_cast<int>(slot_of.size());
      TileInstance t;
      t.source_first = range->second.first;
      t.source_count = range->second.second;
      t.cos_alpha = std::cos(vd.rotation);
      t.sin_alpha = std::sin(vd.rotation);
      t.tile_x = static_cast<float>((n_slot % tiles_x) * tile);
      t.tile_y = static_cast<float>((n_slot / tiles_x) * tile);
      tiles.push_back(t);
      batch.max_source = std::max(batch.max_source, t.source_count);
      slot = slot_of.emplace(key, static_cast<int>(tiles.size() - 1)).first;
    }
    VoteInstance& v = votes[i];
    v.tile_x = tiles[static_cast<size_t>(slot->second)].tile_x;
    v.tile_y = tiles[static_cast<size_t>(slot->second)].tile_y;
    const GeodesicDisc& dst = *vd.target;
    v.target_first = static_cast<int>(target_corners.size() / 4);
    for (size_t fi = 0; fi < dst.faces.size(); ++fi) {
      const int face = dst.face_ids[fi];
      if (face < 0 || static_cast<size_t>(face) >= target_faces.size() || !target_faces[face])
        continue;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2f x = dst.coords[dst.faces[fi][k]];
        const Eigen::Vector2f t =
            texel_of(mesh, mesh.face_uv(face, k), W, H) -
            Eigen::Vector2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
        target_corners.insert(target_corners.end(), {x.x(), x.y(), t.x(), t.y()});
      }
      ++v.target_count;
    }
    batch.max_target = std::max(batch.max_target, v.target_count);
  }
  batch.tiles_end = tiles.size();
  batch.votes_end = votes.size();
  if (batch.votes_end > batch.votes_begin) batches.push_back(batch);
  const size_t corner_rows_limit = static_cast<size_t>(caps.max_texture_size) * kGeometryWidth;
  if (source_corners.size() / 4 > corner_rows_limit ||
      target_corners.size() / 4 > corner_rows_limit) {
    return fail("too many disc faces for one corner texture");
  }

  // Accumulators: three RGBA32F targets over the roi, cleared to zero.
  glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
  for (int k = 0; k < 3; ++k) {
    define_float_texture(s.sums[k].get(), GL_RGBA32F, GL_RGBA, roi.width, roi.height, nullptr);
    glFramebufferTexture2D(GL_FRAMEBUFFER, static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + k),
                           GL_TEXTURE_2D, s.sums[k].get(), 0);
  }
  const GLenum draw_buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, draw_buffers);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return fail("the RGBA32F accumulators are not a complete framebuffer");
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);

  if (!batches.empty()) {
    // Inputs: the atlas (rows as the image's) and the corner textures.
    // RGBA32F: four-channel float texels are llvmpipe's fast path.
    cv::Mat lab;
    cv::cvtColor(problem.lab, lab, cv::COLOR_BGR2BGRA);  // channel order kept, a 4th appended
    define_float_texture(s.lab.get(), GL_RGBA32F, GL_RGBA, W, H, lab.data);
    upload_corners(s.source_corners.get(), source_corners);
    upload_corners(s.target_corners.get(), target_corners);

    size_t most_tiles = 0;
    for (const Batch& b : batches) most_tiles = std::max(most_tiles, b.tiles_end - b.tiles_begin);
    const int tile_rows = static_cast<int>((most_tiles + tiles_x - 1) / tiles_x);
    const int tile_w = std::min<int>(tiles_x, static_cast<int>(most_tiles)) * tile,
              tile_h = tile_rows * tile;
    glBindFramebuffer(GL_FRAMEBUFFER, s.tile_fbo.get());
    define_float_texture(s.tiles.get(), GL_RGBA32F, GL_RGBA, tile_w, tile_h, nullptr);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, s.tiles.get(), 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return fail("the RGBA32F tile image is not a complete framebuffer");
    glBindVertexArray(s.vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, s.tile_instances.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(tiles.size() * sizeof(TileInstance)),
                 tiles.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, s.vote_instances.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(votes.size() * sizeof(VoteInstance)),
                 votes.data(), GL_STREAM_DRAW);
    for (GLuint loc : {0u, 1u, 2u}) {
      glEnableVertexAttribArray(loc);
      glVertexAttribDivisor(loc, 1);
    }

    // The CPU's per-disc constants.
    const float origin = -0.5f * static_cast<float>(tile) * h;
    const float inv_two_sigma2 = 1.0f / (2.0f * problem.sigma * problem.sigma);

    const GLuint p1 = s.intermediate.get(), p2 = s.accumulate.get();
    glUseProgram(p1);
    glUniform1i(uniform(p1, "u_geometry"), 0);
    glUniform1i(uniform(p1, "u_lab"), 1);
    glUniform1i(uniform(p1, "u_geometry_width"), kGeometryWidth);
    glUniform1f(uniform(p1, "u_origin"), origin);
    glUniform1f(uniform(p1, "u_h"), h);
    glUniform2f(uniform(p1, "u_target_size"), static_cast<float>(tile_w),
                static_cast<float>(tile_h));
    glUniform1f(uniform(p1, "u_reach2"), reach * reach);
    glUniform1f(uniform(p1, "u_inv_two_sigma2"), inv_two_sigma2);
    glUniform1f(uniform(p1, "u_tile_size"), static_cast<float>(tile));
    glUseProgram(p2);
    glUniform1i(uniform(p2, "u_geometry"), 0);
    glUniform1i(uniform(p2, "u_tiles"), 1);
    glUniform1i(uniform(p2, "u_geometry_width"), kGeometryWidth);
    glUniform2f(uniform(p2, "u_target_size"), static_cast<float>(roi.width),
                static_cast<float>(roi.height));
    glUniform1f(uniform(p2, "u_origin"), origin);
    glUniform1f(uniform(p2, "u_h"), h);
    glUniform1f(uniform(p2, "u_radius"), radius);
    glUniform1i(uniform(p2, "u_tile_size"), tile);

    const auto at = [](size_t first, size_t stride, size_t member) {
      return reinterpret_cast<const void*>(static_cast<std::uintptr_t>(first * stride + member));
    };
    for (const Batch& b : batches) {
      // Pass 1: the intermediate images, overwritten in primitive order as the CPU does.
      glBindFramebuffer(GL_FRAMEBUFFER, s.tile_fbo.get());
      glViewport(0, 0, tile_w, tile_h);
      glDisable(GL_BLEND);
      glClear(GL_COLOR_BUFFER_BIT);
      glUseProgram(p1);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, s.source_corners.get());
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, s.lab.get());
      glBindBuffer(GL_ARRAY_BUFFER, s.tile_instances.get());
      glEnableVertexAttribArray(1);
      glVertexAttribIPointer(
          0, 2, GL_INT, sizeof(TileInstance),
          at(b.tiles_begin, sizeof(TileInstance), offsetof(TileInstance, source_first)));
      glVertexAttribPointer(
          1, 2, GL_FLOAT, GL_FALSE, sizeof(TileInstance),
          at(b.tiles_begin, sizeof(TileInstance), offsetof(TileInstance, cos_alpha)));
      glVertexAttribPointer(
          2, 2, GL_FLOAT, GL_FALSE, sizeof(TileInstance),
          at(b.tiles_begin, sizeof(TileInstance), offsetof(TileInstance, tile_x)));
      if (b.max_source > 0) {
        glDrawArraysInstanced(GL_TRIANGLES, 0, 3 * b.max_source,
                              static_cast<GLsizei>(b.tiles_end - b.tiles_begin));
        ++s.draw_calls;
      }
      // Pass 2: accumulate into the roi by additive blending.
      glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
      glViewport(0, 0, roi.width, roi.height);
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE, GL_ONE);
      glUseProgram(p2);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, s.target_corners.get());
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, s.tiles.get());
      glBindBuffer(GL_ARRAY_BUFFER, s.vote_instances.get());
      glDisableVertexAttribArray(1);  // the accumulation reads no rotation
      glVertexAttribIPointer(
          0, 2, GL_INT, sizeof(VoteInstance),
          at(b.votes_begin, sizeof(VoteInstance), offsetof(VoteInstance, target_first)));
      glVertexAttribPointer(
          2, 2, GL_FLOAT, GL_FALSE, sizeof(VoteInstance),
          at(b.votes_begin, sizeof(VoteInstance), offsetof(VoteInstance, tile_x)));
      if (b.max_target > 0) {
        glDrawArraysInstanced(GL_TRIANGLES, 0, 3 * b.max_target,
                              static_cast<GLsizei>(b.votes_end - b.votes_begin));
        ++s.draw_calls;
      }
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, 0);  // the tiles are a render target again next batch
    }
    glDisable(GL_BLEND);
    glBindVertexArray(0);
  }

  // Read the sums back (GL row y = roi row y: no flip) and divide by the weight.
  glBindFramebuffer(GL_FRAMEBUFFER, s.sum_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  cv::Mat sums[3];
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
