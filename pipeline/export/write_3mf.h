// The print file: a 3MF package (lib3mf 1.8) in millimetres holding the printable toy
// (pipeline/print/make_printable.h, already in the printer's frame), textured through the 3MF
// Materials and Properties extension: one texture2d (the PNG atlas) and per-triangle tex2coord
// properties.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"

#include <filesystem>
#include <string>

namespace cs {

struct Write3mfOptions {
  std::string object_name = "creature";  // the mesh object's name in the package
};

// Writes `path` (e.g. DIR/creature.3mf). `toy` is in the printer's frame (millimetres, z up);
// the file's vertices are its V as 32-bit floats, with one build item (identity transform). Texture
// coordinates are mesh.uv unchanged (3MF, like OBJ, puts (0,0) at the bottom-left of the image).
// Written to a temporary name and renamed. Errors: kInvalidInput (the mesh cannot be written),
// kFormat (PNG encoding or lib3mf refused the data), kIo (the package could not be written).
PipelineExpected<void> write_3mf(const TexturedMesh& toy, const Write3mfOptions& options,
                                 const std::filesystem::path& path);

}  // namespace cs
