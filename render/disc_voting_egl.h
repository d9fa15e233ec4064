// The "egl" DiscVoter (paper section 5.1, Fig. 10; issue #4): disc voting on GLES 3 through an
// offscreen EGL context. It computes what CpuDiscVoter (pipeline/texture/disc_voting.h) computes,
// in two instanced passes per batch of discs:
//   1. intermediate images: each distinct (source disc D(q), rotation alpha) of the problem's
//   votes,
//      D(q)'s GPC turned by -alpha, is rasterised into its own tile of an RGBA32F image
//      (premultiplied L*a*b* * w, w) with the Gaussian falloff w, reading the atlas bilinearly
//      (one instance per tile; gl_InstanceID's geometry fetched by gl_VertexID from a texture of
//      GPC and atlas texel coordinates; faces wholly beyond the pixels the CPU writes are left
//      out). Votes that share a source disc and a rotation (rotations are multiples of 2 pi / n)
//      share the tile: the CPU would build the same image for each;
//   2. one instance per vote: the target disc D(p)'s target faces are rasterised in the roi with
//      their GPC as attribute; each texel reads the vote's tile at the GPC and at the +x/+y taps
//      (bilinear, as the CPU) and adds (w * colour, w), w * grad_x and w * grad_y into three
//      float render targets by additive blending, in vote order.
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
  // Side limit (texels) of the image holding the intermediate images: votes beyond what one such
  // image holds go in further batches.
  int max_tile_image_size = 2048;
};

class EglDiscVoter final : public DiscVoter {
 public:
  // Null with `error` set when there is no context, no float render targets or float blending, or
  // a shader does not compile.
  static std::unique_ptr<EglDiscVoter> create(std::string& error,
                                              const EglDiscVoterOptions& options = {});
  ~EglDiscVoter() override;
  EglDiscVoter(const EglDiscVoter&) = delete;
  EglDiscVoter& operator=(const EglDiscVoter&) = delete;

  std::string name() const override { return "egl"; }
  // Same contract as CpuDiscVoter::vote; false (with the reason) on an incomplete problem, a disc
  // or roi larger than the context's textures, or a GL error.
  bool vote(const VotingProblem& problem, VoteResult& result, std::string* error) override;

  const EglContext& context() const;
  // Instanced draw calls issued by the last vote() (two per batch).
  int last_draw_calls() const;

 private:
  struct State;
  explicit EglDiscVoter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace cs::render
