// Wavefront OBJ for the creature mesh (drawing frame, pixels): one `o` object per closed part
// until the parts are joined, vertices and triangular faces only.
#pragma once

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

struct ObjReadResult {
  TriMesh mesh;  // all objects merged, indices into the merged vertex list
  int objects = 0;
  std::string error;
};

// Reads `v` and `f` records (polygons are fanned; `v/vt/vn` forms accepted).
ObjReadResult read_obj(const std::filesystem::path& file);

}  // namespace cs
