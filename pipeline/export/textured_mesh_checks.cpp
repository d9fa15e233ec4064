#include "pipeline/export/textured_mesh_checks.h"

namespace cs {

std::string check_textured_mesh(const TexturedMesh& m, const std::string& what) {
  const std::string prefix = what + ": ";
  if (m.mesh.F.rows() == 0) return prefix + "the mesh has no faces";
  if (m.mesh.V.rows() == 0) return prefix + "the mesh has no vertices";
  if (!m.mesh.V.allFinite()) return prefix + "the mesh has non-finite vertex coordinates";
  if (m.mesh.F.minCoeff() < 0 || m.mesh.F.maxCoeff() >= m.mesh.V.rows())
    return prefix + "a face index is outside the vertex list";
  if (m.face_uv.rows() != m.mesh.F.rows())
    return prefix + "face_uv has " + std::to_string(m.face_uv.rows()) + " rows for " +
           std::to_string(m.mesh.F.rows()) + " faces";
  if (m.uv.rows() == 0) return prefix + "the mesh has no texture coordinates";
  if (m.face_uv.minCoeff() < 0 || m.face_uv.maxCoeff() >= m.uv.rows())
    return prefix + "a face_uv index is outside the uv list";
  if (!m.uv.allFinite()) return prefix + "a texture coordinate is not finite";
  if (m.texture.empty()) return prefix + "the texture is empty";
  if (m.texture.type() != CV_8UC3) return prefix + "the texture is not 8-bit, 3-channel";
  return {};
}

}  // namespace cs
