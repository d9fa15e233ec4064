// Wavefront OBJ for the creature mesh (drawing frame, pixels): one `o` object per closed part
// until the parts are joined, vertices and triangular faces only; or one textured object with
// per-corner `vt` indices (and optionally `vn`) once the mesh is textured.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/mesh.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cs {

struct NamedMesh {
  std::string name;
  TriMesh mesh;
};

std::string obj_text(const std::vector<NamedMesh>& objects);

// One textured object: `mtllib`, `usemtl`, `v`, `vt` (uv rows as given: OBJ's (0,0) is the
// bottom-left of the image), `vn` when `normals` is non-null (#V x 3, one per vertex) and
// `f v/vt[/vn]` with face_uv giving the vt of each corner. Indices must be in range.
std::string textured_obj_text(const std::string& name, const TriMesh& mesh,
                              const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& face_uv,
                              const std::string& mtllib, const std::string& material,
                              const Eigen::MatrixX3d* normals = nullptr);

struct ObjMesh {
  TriMesh mesh;  // all objects merged, indices into the merged vertex list
  int objects = 0;
  // `vt` records (#UV x 2) and, when every face names a vt for each corner, their indices
  // (#F x 3, fanned like F); otherwise face_uv is empty.
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i face_uv;
  std::string mtllib;  // the first `mtllib` file name, if any
};

// Reads `v`, `vt`, `mtllib` and `f` records (polygons are fanned; `v`, `v/vt`, `v//vn` and
// `v/vt/vn` corners accepted; negative indices count back from the last record). Errors: kIo
// (FILE: cannot open) or kFormat (FILE:LINE: what is wrong).
PipelineExpected<ObjMesh> read_obj(const std::filesystem::path& file);

}  // namespace cs
