// The one input check the exporters share: a TexturedMesh they can write without reading out of
// bounds or producing a file a slicer or viewer would reject.
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <string>

namespace cs {

// Empty when `mesh` has >= 1 face, finite vertices, face indices within V, face_uv with one row
// per face and indices within uv, finite uv, and a non-empty CV_8UC3 texture; otherwise what is
// wrong, prefixed with `what` (e.g. "creature.3mf").
std::string check_textured_mesh(const TexturedMesh& mesh, const std::string& what);

}  // namespace cs
