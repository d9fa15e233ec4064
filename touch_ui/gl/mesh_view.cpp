#include "touch_ui/gl/mesh_view.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace cs::touch_ui {

using render::Error;
using render::RenderErrc;

namespace {

constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat3 rotation;
uniform vec3 centre;
uniform vec2 scale;     // pixels-to-clip per axis of the viewport
uniform float radius;
uniform float flip;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  vec3 q = rotation * (position - centre);
  gl_Position = vec4(q.x * scale.x, q.y * scale.y * flip, -q.z / (radius * 1.05), 1.0);
  v_normal = rotation * normal;
  v_uv = uv;
})";

constexpr const char* kFragmentShader = R"(#version 300 es
precision mediump float;
in vec3 v_normal;
in vec2 v_uv;
uniform int textured;
uniform vec3 flat_colour;
uniform sampler2D albedo;
out vec4 fragment;
void main() {
  vec3 base = textured == 1 ? texture(albedo, v_uv).rgb : flat_colour;
  vec3 n = normalize(v_normal);
  vec3 l = normalize(vec3(-0.35, 0.5, 1.0));
  float shade = 0.5 + 0.5 * abs(dot(n, l));
  fragment = vec4(base * shade, 1.0);
})";

struct Vertex {
  float p[3], n[3], uv[2];
};

}  // namespace

render::Expected<std::unique_ptr<MeshView>> MeshView::create() {
  auto program = render::link_program(kVertexShader, kFragmentShader);
  if (!program)
    return Unexpected(Error{program.error().code, "mesh view shader: " + program.error().message});
  std::unique_ptr<MeshView> v(new MeshView);
  v->program_ = std::move(*program);
  v->vao_ = render::make_vertex_array();
  v->vbo_ = render::make_buffer();
  glBindVertexArray(v->vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, v->vbo_.get());
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, p)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, n)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(offsetof(Vertex, uv)));
  glBindVertexArray(0);
  return v;
}

void MeshView::upload(const TriMesh& mesh, const Eigen::MatrixX2d* uv,
                      const Eigen::MatrixX3i* face_uv) {
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  std::vector<Vertex> vertices;
  vertex_count_ = 0;
  if (nv == 0 || nf == 0) return;
  // Area-weighted vertex normals; faces with an index out of range are skipped.
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(nv, 3);
  auto valid = [&](Eigen::Index f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv) return false;
      if (uv && ((*face_uv)(f, k) < 0 || (*face_uv)(f, k) >= uv->rows())) return false;
    }
    return true;
  };
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (!valid(f)) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) normals.row(mesh.F(f, k)) += n.transpose();
  }
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  for (int d = 0; d < 3; ++d) centre_[d] = static_cast<float>(c[d]);
  radius_ = static_cast<float>(std::max(1e-6, 0.5 * (hi - lo).norm()));
  double rxz = 1e-6;
  for (Eigen::Index i = 0; i < nv; ++i) {
    rxz = std::max(rxz, std::hypot(mesh.V(i, 0) - c.x(), mesh.V(i, 2) - c.z()));
  }
  radius_xz_ = static_cast<float>(rxz);
  half_height_ = static_cast<float>(std::max(1e-6, 0.5 * (hi.y() - lo.y())));
  vertices.reserve(static_cast<size_t>(nf * 3));
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (!valid(f)) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = mesh.F(f, k);
      Vertex v{};
      Eigen::Vector3d n = normals.row(i);
      if (n.norm() > 0) n.normalize();
      for (int d = 0; d < 3; ++d) {
        v.p[d] = static_cast<float>(mesh.V(i, d));
        v.n[d] = static_cast<float>(n[d]);
      }
      if (uv) {
        v.uv[0] = static_cast<float>((*uv)((*face_uv)(f, k), 0));
        v.uv[1] = static_cast<float>((*uv)((*face_uv)(f, k), 1));
      }
      vertices.push_back(v);
    }
  }
  glBindBuffer(GL_ARRAY_BUFFER, vbo_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
               vertices.data(), GL_STATIC_DRAW);
  vertex_count_ = static_cast<int>(vertices.size());
}

void MeshView::set_mesh(const TriMesh& mesh) {
  texture_.reset();
  upload(mesh, nullptr, nullptr);
}

render::Status MeshView::set_textured_mesh(const TexturedMesh& mesh) {
  texture_.reset();
  if (mesh.texture.empty() || mesh.face_uv.rows() != mesh.mesh.F.rows()) {
    upload(mesh.mesh, nullptr, nullptr);
    return Unexpected(Error{RenderErrc::kInvalidArgument,
                            "mesh view: the mesh has no texture or face_uv; drawn untextured"});
  }
  auto texture = render::upload_texture(mesh.texture, {true, true, GL_CLAMP_TO_EDGE});
  if (!texture) {
    upload(mesh.mesh, nullptr, nullptr);
    return Unexpected(Error{texture.error().code, "mesh view: " + texture.error().message});
  }
  texture_ = std::move(*texture);
  upload(mesh.mesh, &mesh.uv, &mesh.face_uv);
  return {};
}

void MeshView::draw(const Rect& r, int frame_w, int frame_h, bool flip_y, float yaw, float pitch,
                    Color flat) {
  if (vertex_count_ == 0 || r.w < 1 || r.h < 1) return;
  const int x = static_cast<int>(r.x), w = static_cast<int>(r.w), h = static_cast<int>(r.h);
  const int y = flip_y ? static_cast<int>(r.y) : frame_h - static_cast<int>(r.y) - h;
  glViewport(x, y, w, h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(x, y, w, h);
  glClearDepthf(1.0f);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  const Eigen::Matrix3f rotation = (Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitX()) *
                                    Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitY()))
                                       .toRotationMatrix();
  const GLuint p = program_.get();
  glUseProgram(p);
  glUniformMatrix3fv(glGetUniformLocation(p, "rotation"), 1, GL_FALSE, rotation.data());
  glUniform3fv(glGetUniformLocation(p, "centre"), 1, centre_);
  // Fit: the width the model can have at any yaw, and its height (with room for the pitch),
  // 8 % margin; pixels per mesh unit, then to clip units per axis.
  const float px_per_unit = 0.92f * std::min(0.5f * static_cast<float>(w) / radius_xz_,
                                             0.5f * static_cast<float>(h) / (1.2f * half_height_));
  glUniform2f(glGetUniformLocation(p, "scale"), px_per_unit / (0.5f * static_cast<float>(w)),
              px_per_unit / (0.5f * static_cast<float>(h)));
  glUniform1f(glGetUniformLocation(p, "radius"), radius_);
  glUniform1f(glGetUniformLocation(p, "flip"), flip_y ? -1.0f : 1.0f);
  glUniform1i(glGetUniformLocation(p, "textured"), texture_ ? 1 : 0);
  glUniform3f(glGetUniformLocation(p, "flat_colour"), flat.r / 255.0f, flat.g / 255.0f,
              flat.b / 255.0f);
  glUniform1i(glGetUniformLocation(p, "albedo"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture_ ? texture_->get() : 0);
  glBindVertexArray(vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, vertex_count_);
  glBindVertexArray(0);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, frame_w, frame_h);
}

}  // namespace cs::touch_ui
