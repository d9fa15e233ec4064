// The viewer file: glTF 2.0 binary written by Draco 1.5's GltfEncoder, geometry compressed with
// KHR_draco_mesh_compression, the PNG atlas embedded as the base-colour texture.
//
// Frame: glTF is Y up, metres, front facing +Z. The drawing frame (pixels) maps to it by the
// print transform (so it has the print's size) followed by moving the plate centre to the origin
// and turning the printer's z back up:
//   glTF (x, y, z) = ((p.x - c.x), p.z, -(p.y - c.y)) / 1000,  p = s * (X, -Z, Y) + t,
// which is glTF = (s / 1000) * (X, Y, Z) + const: no rotation from the drawing frame, the child's
// view of the creature is glTF's front view. The lowest point is at y = 0 and the x-z bounding
// box is centred on the origin.
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/export/print_transform.h"

#include <filesystem>
#include <string>

namespace cs {

struct WriteGlbOptions {
  PrintTransformOptions print;  // height (the plate centre drops out, see above)
  // Draco quantisation. 14 position bits put every vertex within extent / (2 * 16383) of its
  // true place (80 mm tall: < 2.5 micrometres); 12 texture-coordinate bits within 1 / 8190 of
  // it, an eighth of a texel of a 1024 atlas.
  int position_bits = 14;
  int tex_coord_bits = 12;
  int compression_level = 7;  // Draco's 0 (fast) .. 10 (small)
  std::string name = "creature";
};

// The glTF-frame positions (#V x 3, metres) `write_glb` stores for drawing-frame V.
Eigen::MatrixX3d glb_positions(const PrintTransform& transform,
                               const PrintTransformOptions& options, const Eigen::MatrixX3d& V);

// Writes `path` (e.g. DIR/creature.glb) atomically. Texture coordinates are stored in glTF's
// convention (v down: v_gltf = 1 - v). Returns an empty string on success, else what failed.
std::string write_glb(const TexturedMesh& mesh, const WriteGlbOptions& options,
                      const std::filesystem::path& path);

}  // namespace cs
