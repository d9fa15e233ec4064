// The "egl" DiscVoter (paper section 5.1, Fig. 10; issue #4): disc voting on GLES 3 through an
// offscreen EGL context. It computes what CpuDiscVoter (pipeline/texture/disc_voting.h) computes,
// in two passes:
//   1. intermediate images: each source disc D(q) that has no tile yet is rasterised in its own
//      GPC into a tile of an RGBA32F tile image (premultiplied L*a*b* * w, w) with the Gaussian
//      falloff w, reading the atlas bilinearly (one indexed draw of all new tiles' faces; faces
//      wholly beyond the pixels the CPU writes are left out). A tile depends on D(q) alone (the
//      rotation is applied in pass 2), so every vote of D(q) reads the same tile, and under one
//      VotingProblem::cache_key the tiles are kept from vote to vote: only source discs new to
//      the scale are drawn;
//   2. one instanced quad per rectangle of roi texels holding a target disc's target faces
//      within the radius (usually one per disc); a face map kept under the key gives, per texel
//      of the rectangle, the face whose triangle holds its centre, and a record per face its
//      affine map from roi texels to the disc's GPC (and so the +x/+y taps). Per vote (a small
//      texture) the tile and the rotation alpha: each texel reads the tile at the GPC turned by
//      alpha and at the turned taps (bilinear, as the CPU) and adds (w * colour, w), w * grad_x
//      and w * grad_y into three float render targets by additive blending, in vote order (one
//      draw per run of votes whose target discs are consecutive under the key). On llvmpipe,
//      which shades whole blocks of texels per primitive, this costs far less than drawing the
//      discs' triangles of a few texels each.
// The sums are read back and divided by the weight. The accumulators are RGBA32F and need
// EXT_color_buffer_float and EXT_float_blend (Mesa llvmpipe has both); without them create()
// fails with the reason and the caller votes on the CPU.
//
// The voter owns its EGL context and makes it current at the start of every vote() (other GL
// users in the process, such as the mesh renderer, leave theirs current); it restores nothing.
#pragma once

#include "pipeline/texture/disc_voting.h"
#include "render/egl_context.h"

#include <memory>
#include <string>

namespace cs::render {

struct EglDiscVoterOptions {
  EglContextOptions context;  // platform by name ("auto": CS_EGL_PLATFORM or the first that works)
  // Side limit (texels) of the image holding the intermediate images (allocated as far as the
  // tiles need it). When a vote's source discs do not all fit, the kept tiles are dropped and the
  // votes go in further rounds (two or more draw calls each).
  int max_tile_image_size = 4096;
};

class EglDiscVoter final : public DiscVoter {
 public:
  // An error (kUnavailable) when there is no context, no float render targets or float
  // blending, or a shader does not compile.
  static PipelineExpected<std::unique_ptr<EglDiscVoter>> create(
      const EglDiscVoterOptions& options = {});
  ~EglDiscVoter() override;
  EglDiscVoter(const EglDiscVoter&) = delete;
  EglDiscVoter& operator=(const EglDiscVoter&) = delete;

  std::string name() const override { return "egl"; }
  // Same contract as CpuDiscVoter::vote; an error on an incomplete problem (kInvalidInput), a
  // disc or roi larger than the context's textures, or a GL error (kRender).
  PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) override;

  const EglContext& context() const;
  // Draw calls issued by the last vote() (three per round when the votes' target discs come in
  // the order of the first vote under the key: new tiles zeroed, new tiles drawn, votes added).
  int last_draw_calls() const;
  // Intermediate images the last vote() drew (the others were kept from earlier votes).
  size_t last_new_tiles() const;

 private:
  struct State;
  explicit EglDiscVoter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace cs::render
