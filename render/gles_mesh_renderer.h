// The "egl" MeshRenderer: GLES 3 on an offscreen EGL context (render/egl_context.h).
// Indexed vertex buffers (positions, smooth normals, uv; split at UV seams), a textured shader with
// optional headlight, a depth test, 4x MSAA (or what the context allows) and a trilinear texture
// (not anisotropic: llvmpipe's anisotropic filter blurs even head-on views). Texture coordinates
// follow cs::TexturedMesh (texel centres at (c + 0.5) / width), the image is uploaded flipped so
// GL's t axis matches, and output pixel centres sit at +0.5, so the drawing view at scale 1 samples
// every texel at its centre.
// The renderer owns its EGL context and makes it current in render(), leaving it current: other
// GL users in the process (inpainting) call their context's make_current() before their GL calls.
#pragma once

#include "pipeline/export/mesh_renderer.h"
#include "render/egl_context.h"

#include <memory>
#include <string>

namespace cs::render {

// A renderer on its own context, or why there is none (kUnavailable: no EGL, no GLES 3).
PipelineExpected<std::unique_ptr<MeshRenderer>> make_gles_mesh_renderer(
    const EglContextOptions& context = {});

// Registers "egl" (make_gles_mesh_renderer with default options) with cs::create_mesh_renderer.
// Call once at start-up from programs that render (the CLI, the kiosk, tests); idempotent.
void register_mesh_renderers();

}  // namespace cs::render
