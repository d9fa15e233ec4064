// The viewer-side copy of the creature: Wavefront OBJ + MTL + PNG texture, in the drawing frame
// (pixels, X right, Y up, Z toward the viewer), as named in shared/contracts/cli.md.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"

#include <filesystem>
#include <string>

namespace cs {

struct WriteTexturedObjOptions {
  bool normals = false;               // also write area-weighted vertex normals (`vn`)
  std::string material = "creature";  // the `newmtl` / `usemtl` name
};

// Writes `obj_path` (e.g. DIR/creature.obj) and, beside it, <stem>.mtl and <stem>_texture.png
// (map_Kd). The OBJ carries mesh.V unchanged, uv as `vt` (OBJ's (0,0) = bottom-left, as in
// TexturedMesh) and per-corner vt indices from face_uv. Each file is written to a temporary
// name and renamed; the OBJ comes last, so a present OBJ means its MTL and PNG are there too.
// Errors: kInvalidInput (the mesh or material name cannot be written), kFormat (PNG encoding
// failed), kIo (a file could not be written); on failure the MTL and PNG this call wrote are
// removed again (nothing is left half-written).
PipelineExpected<void> write_textured_obj(const TexturedMesh& mesh,
                                          const WriteTexturedObjOptions& options,
                                          const std::filesystem::path& obj_path);

// Reads back what write_textured_obj wrote: `obj_path` and <stem>_texture.png beside it. The
// mesh has V, F; uv, face_uv and texture only when the PNG reads and every face has uvs (a
// missing or unreadable texture leaves it untextured, not an error). Errors: the OBJ could not
// be read (read_obj's kIo or kFormat), or has no faces (kFormat).
PipelineExpected<TexturedMesh> read_textured_obj(const std::filesystem::path& obj_path);

}  // namespace cs
