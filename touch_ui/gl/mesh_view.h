// A shaded (optionally textured) mesh drawn with GLES into a rectangle of the UI's frame: the
// annotate screen's live 3D view of the part being modelled and the preview's turntable.
// In: a cs::TriMesh or cs::TexturedMesh in the drawing frame (pixels, X right, Y up, Z toward the
// viewer). It is centred on its bounding box and fitted to the rectangle; yaw turns it about the
// vertical axis, pitch tilts it. render/'s MeshRenderer renders into its own framebuffer and
// context and reads back to the CPU, so it cannot draw into the UI's frame: this is a small
// shader of the same shading (two-sided Lambert from above-left, ambient).
#pragma once

#include <memory>

#include "pipeline/core/mesh.h"
#include "pipeline/core/textured_mesh.h"
#include "render/expected.h"
#include "render/gl_resources.h"
#include "touch_ui/gl/painter.h"

namespace cs::touch_ui {

class MeshView {
 public:
  static render::Expected<std::unique_ptr<MeshView>> create();

  // Uploads a mesh (replaces the previous one). Empty meshes draw nothing.
  void set_mesh(const TriMesh& mesh);
  render::Status set_textured_mesh(const TexturedMesh& mesh);
  bool empty() const { return vertex_count_ == 0; }
  int triangles() const { return vertex_count_ / 3; }

  // Draws into `r` (screen pixels, origin top left) of a `frame_w` x `frame_h` framebuffer that
  // is bound. flip_y as for Painter::begin_frame. Clears depth inside r only.
  void draw(const Rect& r, int frame_w, int frame_h, bool flip_y, float yaw_rad, float pitch_rad,
            Color flat_colour);

 private:
  MeshView() = default;
  void upload(const TriMesh& mesh, const Eigen::MatrixX2d* uv, const Eigen::MatrixX3i* face_uv);
  render::GlProgram program_;
  render::GlVertexArray vao_;
  render::GlBuffer vbo_;
  std::optional<render::GlTexture> texture_;
  int vertex_count_ = 0;
  float centre_[3] = {0, 0, 0};
  float radius_ = 1;     // bounding sphere, for depth
  float radius_xz_ = 1;  // farthest from the vertical axis: the width at any yaw
  float half_height_ = 1;
};

}  // namespace cs::touch_ui
