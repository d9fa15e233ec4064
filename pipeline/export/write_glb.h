// The viewer file: glTF 2.0 binary written by Draco 1.5's GltfEncoder, geometry compressed with
// KHR_draco_mesh_compression, the PNG atlas embedded as the base-colour texture.
//
// Frame: glTF is Y up, metres, front facing +Z. The printable toy (printer frame, millimetres,
// z up) maps to it by moving its x-y bounding-box centre c to the origin and turning the
// printer's z back up:
//   glTF (x, y, z) = ((p.x - c.x), p.z - min z, -(p.y - c.y)) / 1000,
// so the toy has the print's size, stands on y = 0, and the drawing's view of a creature that
// stands on the drawing's up is glTF's front view.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"

#include <filesystem>
#include <string>

namespace cs {

struct WriteGlbOptions {
  // Draco quantisation. 14 position bits put every vertex within extent / (2 * 16383) of its
  // true place (80 mm tall: < 2.5 micrometres); 12 texture-coordinate bits within 1 / 8190 of
  // it, an eighth of a texel of a 1024 atlas.
  int position_bits = 14;
  int tex_coord_bits = 12;
  int compression_level = 7;  // Draco's 0 (fast) .. 10 (small)
  std::string name = "creature";
};

// The glTF-frame positions (#V x 3, metres) `write_glb` stores for printer-frame P (mm).
Eigen::MatrixX3d glb_positions(const Eigen::MatrixX3d& P);

// Writes `path` (e.g. DIR/creature.glb) atomically. Texture coordinates are stored in glTF's
// convention (v down: v_gltf = 1 - v). `toy` is the printable toy in the printer frame
// (millimetres). Errors: kInvalidInput (the mesh or options cannot be written), kFormat (PNG,
// Draco or glTF encoding refused the data), kIo (the file could not be written).
PipelineExpected<void> write_glb(const TexturedMesh& toy, const WriteGlbOptions& options,
                                 const std::filesystem::path& path);

}  // namespace cs
