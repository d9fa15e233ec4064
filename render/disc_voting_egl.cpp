#include "render/disc_voting_egl.h"

#include "render/gl_resources.h"
#include "render/internal/disc_voting_egl.h"
#include "render/internal/disc_voting_egl_shaders.h"

#include "pipeline/texture/texel_raster.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cs::render {

using egl_voting::distance_to_origin;
using egl_voting::FaceMapAtlas;
using egl_voting::FaceMapImage;
using egl_voting::kAccumulateFragment;
using egl_voting::kAccumulateVertex;
using egl_voting::kIntermediateFragment;
using egl_voting::kIntermediateVertex;
using egl_voting::kZeroFragment;
using egl_voting::Round;
using egl_voting::TargetRange;
using egl_voting::TargetRect;
using egl_voting::TileCache;
using egl_voting::TileLayout;
using egl_voting::TilePlan;

namespace {

// Pass 1's vertices: one per (source disc vertex, uv corner) of a new tile.
struct TileVertex {
  float pixel[2];
  float atlas[2];
  float tile[2];
};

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

// The vote's tile layout: every vote's discs have the radius of the scale (the CPU sizes each
// intermediate image by its target disc's radius; they agree).
bool plan_tiles(const VotingProblem& problem, int side_limit, TileLayout& layout,
                std::string& why) {
  layout.h = 1.0f / problem.texels_per_unit;
  double radius_max = 0;
  for (const VoteDisc& vd : problem.discs) {
    if (!vd.source || !vd.target) {
      why = "a vote without its discs";
      return false;
    }
    radius_max = std::max(radius_max, vd.target->radius);
  }
  layout.radius = static_cast<float>(radius_max);
  layout.reach = layout.radius + 4 * layout.h;
  layout.tile = static_cast<int>(std::ceil(2 * layout.radius / layout.h)) + 2;
  if (layout.tile > side_limit) {
    why = "a disc's intermediate image exceeds the tile image";
    return false;
  }
  layout.side_limit = side_limit;
  layout.tiles_x = side_limit / layout.tile;
  const int tile_rows_max = side_limit / layout.tile;
  layout.capacity = static_cast<size_t>(layout.tiles_x) * static_cast<size_t>(tile_rows_max);
  layout.origin = -0.5f * static_cast<float>(layout.tile) * layout.h;
  return true;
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
  TileCache tile_cache;       // intermediate images kept in the tile image
  int tile_image_height = 0;  // allocated rows (side_limit wide), kept across keys
  FaceMapAtlas face_atlas;    // pass 2's geometry: every target disc seen under the key
  cv::Size sums_size;
  GLint vote_offset = -1;  // the accumulate program's u_vote_offset
  // Scratch kept between votes (fresh allocations of this size cost page faults every vote).
  std::vector<TileVertex> tile_vertex_scratch;
  std::vector<std::uint32_t> tile_index_scratch;
  cv::Mat readback[3];

  void reset(const Key& k) {
    key = k;
    lab_uploaded = false;
    tile_cache.drop();
    face_atlas.clear();
  }

  // The steps of a vote; a false one sets `why`.
  bool clear_accumulators(const cv::Rect& roi, std::string& why);
  void upload_inputs(const VotingProblem& problem, FaceMapImage& face_map,
                     std::vector<float>& vote_data);
  bool grow_tile_image(const TileLayout& layout, const TilePlan& plan, std::string& why);
  void set_uniforms(const VotingProblem& problem, const TileLayout& layout);
  void draw_new_tiles(const Round& round, const VotingProblem& problem, const TileLayout& layout);
  void draw_votes(const Round& round, const VotingProblem& problem);
  void read_sums(const cv::Rect& roi);
  void divide_sums(const cv::Rect& roi, VoteResult& result) const;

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

PipelineExpected<std::unique_ptr<EglDiscVoter>> EglDiscVoter::create(
    const EglDiscVoterOptions& options) {
  auto unavailable = [](const std::string& why) {
    return pipeline_error(PipelineErrc::kUnavailable, "egl voting: " + why);
  };
  auto context = EglContext::create(options.context);
  if (!context) return unavailable(context.error().message);
  const GlCapabilities& caps = (*context)->capabilities();
  if (!caps.color_buffer_float || !caps.float_blend) {
    return unavailable((*context)->gl_renderer() + " lacks " +
                       (caps.color_buffer_float ? "" : "GL_EXT_color_buffer_float ") +
                       (caps.float_blend ? "" : "GL_EXT_float_blend ") +
                       "(RGBA32F render targets with additive blending)");
  }
  auto state = std::make_unique<State>();
  state->options = options;
  state->context = std::move(*context);
  auto intermediate = link_program(kIntermediateVertex, kIntermediateFragment);
  auto zero = link_program(kIntermediateVertex, kZeroFragment);
  auto accumulate = link_program(kAccumulateVertex, kAccumulateFragment);
  if (!intermediate || !zero || !accumulate) {
    return unavailable(!intermediate ? intermediate.error().message
                       : !zero       ? zero.error().message
                                     : accumulate.error().message);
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
  if (Status s = check_gl_errors("egl voting: set-up"); !s)
    return pipeline_error(PipelineErrc::kUnavailable, s.error().message);
  return std::unique_ptr<EglDiscVoter>(new EglDiscVoter(std::move(state)));
}

PipelineExpected<void> EglDiscVoter::vote(const VotingProblem& problem, VoteResult& result) {
  auto fail = [&](const std::string& why, PipelineErrc code = PipelineErrc::kRender) {
    state_->reset({});  // nothing kept from a failed vote
    return pipeline_error(code, "egl voting: " + why);
  };
  if (!problem.mesh || problem.lab.type() != CV_32FC3 || !problem.target_faces ||
      problem.roi.area() <= 0 || problem.texels_per_unit <= 0 || problem.sigma <= 0) {
    return fail("incomplete problem", PipelineErrc::kInvalidInput);
  }
  State& s = *state_;
  s.draw_calls = 0;
  s.last_new_tiles = 0;
  if (Status st = s.context->make_current(); !st) return fail(st.error().message);
  const GlCapabilities& caps = s.context->capabilities();
  const int W = problem.lab.cols, H = problem.lab.rows;
  const cv::Rect roi = problem.roi;
  if (roi.width > caps.max_texture_size || roi.height > caps.max_texture_size ||
      W > caps.max_texture_size || H > caps.max_texture_size) {
    return fail("atlas or roi larger than GL_MAX_TEXTURE_SIZE", PipelineErrc::kInvalidInput);
  }
  std::string why;
  TileLayout layout;
  const int side_limit = std::min(s.options.max_tile_image_size, caps.max_texture_size);
  if (!plan_tiles(problem, side_limit, layout, why)) return fail(why);

  // Kept data is valid for the same key and constants; key 0 keeps nothing.
  const State::Key key{
      problem.cache_key,       problem.mesh,  problem.target_faces, roi, {W, H}, problem.sigma,
      problem.texels_per_unit, layout.radius, layout.tile};
  if (key.cache_key == 0 || !(key == s.key)) s.reset(key);

  // The face-map atlas, rebuilt when a problem brings target discs not seen under this key;
  // then the tile cache: per vote its tile, in rounds of tiles resident together.
  FaceMapImage face_map;
  if (!s.face_atlas.add(problem, layout.radius, caps.max_texture_size, face_map, why))
    return fail(why);
  const size_t allocated = static_cast<size_t>(s.tile_image_height / layout.tile) * layout.tiles_x;
  TilePlan plan = s.tile_cache.plan_rounds(problem, layout, allocated);
  s.last_new_tiles = plan.new_tiles;

  if (!s.clear_accumulators(roi, why)) return fail(why);
  if (!problem.discs.empty()) {
    s.upload_inputs(problem, face_map, plan.vote_data);
    if (!s.grow_tile_image(layout, plan, why)) return fail(why);
    s.set_uniforms(problem, layout);
    for (const Round& round : plan.rounds) {
      s.draw_new_tiles(round, problem, layout);
      s.draw_votes(round, problem);
    }
    glDisable(GL_BLEND);
  }
  s.read_sums(roi);
  if (Status st = check_gl_errors("egl voting"); !st) return fail(st.error().message);
  s.divide_sums(roi, result);
  return {};
}

// Accumulators: three RGBA32F targets over the roi, cleared to zero.
bool EglDiscVoter::State::clear_accumulators(const cv::Rect& roi, std::string& why) {
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);  // the tiles may be a render target below
  glBindFramebuffer(GL_FRAMEBUFFER, sum_fbo.get());
  if (sums_size != roi.size()) {
    for (int k = 0; k < 3; ++k) {
      define_float_texture(sums[k].get(), GL_RGBA32F, GL_RGBA, roi.width, roi.height, nullptr);
      glFramebufferTexture2D(GL_FRAMEBUFFER, static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + k),
                             GL_TEXTURE_2D, sums[k].get(), 0);
    }
    sums_size = roi.size();
  }
  const GLenum draw_buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, draw_buffers);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    why = "the RGBA32F accumulators are not a complete framebuffer";
    return false;
  }
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(0, 0, 0, 0);
  glViewport(0, 0, roi.width, roi.height);
  glClear(GL_COLOR_BUFFER_BIT);
  return true;
}

// Inputs: the atlas (rows as the image's; RGBA32F, llvmpipe's fast path) and the face-map atlas,
// once per key (the source texels do not change under one); the per-vote texture every vote.
void EglDiscVoter::State::upload_inputs(const VotingProblem& problem, FaceMapImage& face_map_image,
                                        std::vector<float>& vote_values) {
  if (!lab_uploaded) {
    cv::Mat lab4;
    cv::cvtColor(problem.lab, lab4, cv::COLOR_BGR2BGRA);  // channel order kept, a 4th appended
    define_float_texture(lab.get(), GL_RGBA32F, GL_RGBA, problem.lab.cols, problem.lab.rows,
                         lab4.data);
    lab_uploaded = true;
  }
  if (!face_atlas.uploaded()) {
    glBindTexture(GL_TEXTURE_2D, face_map.get());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32I, face_map_image.width, face_map_image.height, 0,
                 GL_RED_INTEGER, GL_INT, face_map_image.map.data());
    std::vector<float>& records = face_map_image.records;
    const int record_rows =
        static_cast<int>((records.size() / 4 + kRecordsWidth - 1) / kRecordsWidth);
    records.resize(static_cast<size_t>(std::max(record_rows, 1)) * kRecordsWidth * 4, 0.0f);
    define_float_texture(face_records.get(), GL_RGBA32F, GL_RGBA, kRecordsWidth,
                         std::max(record_rows, 1), records.data());
    const std::vector<TargetRect>& rects = face_atlas.rects();
    glBindBuffer(GL_ARRAY_BUFFER, target_rects.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(rects.size() * sizeof(TargetRect)),
                 rects.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    face_atlas.set_uploaded();
  }
  const int vote_rows = static_cast<int>((problem.discs.size() + kVotesWidth - 1) / kVotesWidth);
  vote_values.resize(static_cast<size_t>(vote_rows) * kVotesWidth * 4, 0.0f);
  define_float_texture(vote_data.get(), GL_RGBA32F, GL_RGBA, kVotesWidth, vote_rows,
                       vote_values.data());
}

// The tile image: side_limit wide, as many rows of tiles as the slots need and a quarter more,
// grown with the kept tiles copied over, kept for later keys (new tiles are zeroed by a quad
// each: it is never cleared).
bool EglDiscVoter::State::grow_tile_image(const TileLayout& layout, const TilePlan& plan,
                                          std::string& why) {
  const int tile = layout.tile, tiles_x = layout.tiles_x, tile_w = layout.side_limit;
  const int rows_needed = static_cast<int>((plan.most_slots + tiles_x - 1) / tiles_x);
  if (tile_image_height >= rows_needed * tile) return true;
  const int height = std::min(layout.side_limit, (rows_needed + rows_needed / 4 + 1) * tile);
  GlTexture grown = make_texture();
  define_float_texture(grown.get(), GL_RGBA32F, GL_RGBA, tile_w, height, nullptr);
  if (tile_image_height > 0 && plan.kept_slots > 0) {
    const int kept_h = static_cast<int>((plan.kept_slots + tiles_x - 1) / tiles_x) * tile;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, copy_fbo.get());
    glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, grown.get(),
                           0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, tile_fbo.get());
    glBlitFramebuffer(0, 0, tile_w, kept_h, 0, 0, tile_w, kept_h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, 0, 0);
  }
  tiles = std::move(grown);
  tile_image_height = height;
  glBindFramebuffer(GL_FRAMEBUFFER, tile_fbo.get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tiles.get(), 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    why = "the RGBA32F tile image is not a complete framebuffer";
    return false;
  }
  return true;
}

// The three programs' uniforms for this vote (texture units: 0 atlas, 1 tiles, 2 votes, 3 face
// map, 4 face records).
void EglDiscVoter::State::set_uniforms(const VotingProblem& problem, const TileLayout& layout) {
  const float tile_w = static_cast<float>(layout.side_limit);
  const float tile_h = static_cast<float>(tile_image_height);
  const float inv_two_sigma2 = 1.0f / (2.0f * problem.sigma * problem.sigma);
  const GLuint p0 = zero.get(), p1 = intermediate.get(), p2 = accumulate.get();
  glUseProgram(p0);
  glUniform2f(uniform(p0, "u_target_size"), tile_w, tile_h);
  glUseProgram(p1);
  glUniform1i(uniform(p1, "u_lab"), 0);
  glUniform1f(uniform(p1, "u_origin"), layout.origin);
  glUniform1f(uniform(p1, "u_h"), layout.h);
  glUniform2f(uniform(p1, "u_target_size"), tile_w, tile_h);
  glUniform1f(uniform(p1, "u_reach2"), layout.reach * layout.reach);
  glUniform1f(uniform(p1, "u_inv_two_sigma2"), inv_two_sigma2);
  glUniform1f(uniform(p1, "u_tile_size"), static_cast<float>(layout.tile));
  glUseProgram(p2);
  glUniform1i(uniform(p2, "u_votes"), 2);
  glUniform1i(uniform(p2, "u_tiles"), 1);
  glUniform1i(uniform(p2, "u_votes_width"), kVotesWidth);
  glUniform2f(uniform(p2, "u_target_size"), static_cast<float>(problem.roi.width),
              static_cast<float>(problem.roi.height));
  glUniform1f(uniform(p2, "u_origin"), layout.origin);
  glUniform1f(uniform(p2, "u_h"), layout.h);
  glUniform1f(uniform(p2, "u_radius2"), layout.radius * layout.radius);
  glUniform1i(uniform(p2, "u_map"), 3);
  glUniform1i(uniform(p2, "u_records"), 4);
  glUniform1i(uniform(p2, "u_records_width"), kRecordsWidth);
  glUniform1i(uniform(p2, "u_tile_size"), layout.tile);
  vote_offset = uniform(p2, "u_vote_offset");
}

// Pass 1: the round's new intermediate images, overwritten in primitive order as the CPU does,
// faces wholly beyond `reach` left out (they write no pixel); each new tile is zeroed first.
void EglDiscVoter::State::draw_new_tiles(const Round& round, const VotingProblem& problem,
                                         const TileLayout& layout) {
  const TexturedMesh& mesh = *problem.mesh;
  const std::vector<std::uint8_t>& target_faces = *problem.target_faces;
  const int W = problem.lab.cols, H = problem.lab.rows;
  const int tile = layout.tile, tiles_x = layout.tiles_x;
  const float origin = layout.origin, h = layout.h;
  glBindFramebuffer(GL_FRAMEBUFFER, tile_fbo.get());
  glViewport(0, 0, layout.side_limit, tile_image_height);
  glDisable(GL_BLEND);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);
  std::vector<TileVertex>& vertex_data = tile_vertex_scratch;
  std::vector<std::uint32_t>& index_data = tile_index_scratch;
  vertex_data.clear();
  index_data.clear();
  for (const auto& [src_ptr, slot] : round.new_tiles) {
    const float tx = static_cast<float>((slot % tiles_x) * tile),
                ty = static_cast<float>((slot / tiles_x) * tile), e = static_cast<float>(tile);
    const auto q = static_cast<std::uint32_t>(vertex_data.size());
    for (const auto& [x, y] : {std::pair{0.0f, 0.0f}, {e, 0.0f}, {0.0f, e}, {e, e}})
      vertex_data.push_back({{tx + x, ty + y}, {0, 0}, {tx, ty}});
    index_data.insert(index_data.end(), {q, q + 1, q + 2, q + 2, q + 1, q + 3});
  }
  const size_t zero_indices = index_data.size();
  CornerVertices corners;
  for (const auto& [src_ptr, slot] : round.new_tiles) {
    const GeodesicDisc& src = *src_ptr;
    const float tx = static_cast<float>((slot % tiles_x) * tile),
                ty = static_cast<float>((slot / tiles_x) * tile);
    corners.reset(src.coords.size());
    for (size_t fi = 0; fi < src.faces.size(); ++fi) {
      const Eigen::Vector3i& f = src.faces[fi];
      if (distance_to_origin(src.coords[f[0]], src.coords[f[1]], src.coords[f[2]]) > layout.reach)
        continue;
      const int face = src.face_ids[fi];
      if (target_faces[static_cast<size_t>(face)]) continue;  // source texels only, as the CPU
      for (int k = 0; k < 3; ++k) {
        const int uv_row = mesh.face_uv(face, k);
        const auto next = static_cast<std::uint32_t>(vertex_data.size());
        index_data.push_back(corners.find_or_add(f[k], uv_row, next, [&] {
          const Eigen::Vector2f p = (src.coords[f[k]] - Eigen::Vector2f(origin, origin)) / h;
          const Eigen::Vector2f t = texel_of(mesh, uv_row, W, H);
          vertex_data.push_back({{tx + p.x(), ty + p.y()}, {t.x(), t.y()}, {tx, ty}});
        }));
      }
    }
  }
  if (index_data.empty()) return;
  glUseProgram(intermediate.get());
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, lab.get());
  glBindVertexArray(tile_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, tile_vertices.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertex_data.size() * sizeof(TileVertex)),
               vertex_data.data(), GL_STREAM_DRAW);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(index_data.size() * sizeof(std::uint32_t)),
               index_data.data(), GL_STREAM_DRAW);
  glUseProgram(zero.get());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(zero_indices), GL_UNSIGNED_INT, nullptr);
  glUseProgram(intermediate.get());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(index_data.size() - zero_indices),
                 GL_UNSIGNED_INT, byte_offset(zero_indices * sizeof(std::uint32_t)));
  draw_calls += 2;
}

// Pass 2: the round's votes, accumulated into the roi by additive blending in vote order; one
// draw per run of votes whose target discs are consecutive in the geometry.
void EglDiscVoter::State::draw_votes(const Round& round, const VotingProblem& problem) {
  glBindFramebuffer(GL_FRAMEBUFFER, sum_fbo.get());
  glViewport(0, 0, problem.roi.width, problem.roi.height);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ONE);
  glUseProgram(accumulate.get());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, tiles.get());
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, vote_data.get());
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, face_map.get());
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_2D, face_records.get());
  glBindVertexArray(target_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, target_rects.get());
  for (size_t i = round.votes_begin; i < round.votes_end;) {
    const TargetRange& first = face_atlas.range(problem.discs[i].target);
    std::uint32_t count = first.count;
    size_t j = i + 1;
    for (; j < round.votes_end; ++j) {
      const TargetRange& next = face_atlas.range(problem.discs[j].target);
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
      ++draw_calls;
    }
    i = j;
  }
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);  // the tiles are a render target again next round
  glActiveTexture(GL_TEXTURE0);
}

// Reads the sums back (GL row y = roi row y: no flip).
void EglDiscVoter::State::read_sums(const cv::Rect& roi) {
  glBindFramebuffer(GL_FRAMEBUFFER, sum_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  for (int k = 0; k < 3; ++k) {
    readback[k].create(roi.size(), CV_32FC4);
    glReadBuffer(static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + k));
    glReadPixels(0, 0, roi.width, roi.height, GL_RGBA, GL_FLOAT, readback[k].data);
  }
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

// The sums divided by the weight: the vote's result.
void EglDiscVoter::State::divide_sums(const cv::Rect& roi, VoteResult& result) const {
  const cv::Mat* sums_read = readback;
  result.colour.create(roi.size(), CV_32FC3);
  result.grad_x.create(roi.size(), CV_32FC3);
  result.grad_y.create(roi.size(), CV_32FC3);
  result.weight.create(roi.size(), CV_32F);
  for (int y = 0; y < roi.height; ++y) {
    const auto* c = sums_read[0].ptr<cv::Vec4f>(y);
    const auto* gx = sums_read[1].ptr<cv::Vec4f>(y);
    const auto* gy = sums_read[2].ptr<cv::Vec4f>(y);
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
}

}  // namespace cs::render
