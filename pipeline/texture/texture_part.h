// Paper 4.3: texturing one part from the drawing (harmonic map, texture-space visibility,
// mirroring of the better-seen half, ill-textured facets).
//
// In: a part mesh (drawing frame, pixels), its symmetry plane, mirror partners (#V), projection
// constraints and the drawing's size. Out: texture coordinates into the drawing in the drawing
// frame (X, Y), pixels -- image (u, v) = (X, H - Y) -- per vertex and per face corner, and
// per-face visible / ill-textured flags.
#pragma once

#include "pipeline/build_creature.h"
#include "pipeline/texture/harmonic_texture.h"
#include "pipeline/texture/mirror_texture.h"
#include "pipeline/texture/texture_visibility.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct TexturePartOptions {
  HarmonicTextureOptions harmonic;
  TexelVisibilityOptions visibility;
};

struct TexturedPart {
  Eigen::MatrixX2d harmonic_coords;  // #V x 2: the harmonic map, before mirroring
  Eigen::MatrixX2d coords;           // #V x 2: the better-seen half copied onto the other
  // 3F x 2, row 3 f + k for corner k of face f: what each face samples. It is `coords`, except on
  // a face whose copied texture is unseen but that is seen itself (or whose mirror image is seen,
  // for a face on the source half): there the seen face's harmonic coordinates are used, so that
  // only faces seen neither directly nor through the mirror stay ill-textured.
  Eigen::MatrixX2d corner_coords;
  std::vector<std::uint8_t> visible;       // #F, with the harmonic coordinates
  std::vector<int> mirror_face;            // #F, -1 where none
  std::vector<std::uint8_t> ill_textured;  // #F: neither the face nor its mirror image is visible
  MirrorTexture mirroring;                 // source_side: which half was copied; visible areas
  int unanchored_vertices = 0;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// One part on its own: only its own surface can hide its texels.
TexturedPart texture_part(const TriMesh& mesh, const Plane& plane, const std::vector<int>& mirror,
                          const std::vector<ProjectionConstraint>& constraints, int drawing_width,
                          int drawing_height, const TexturePartOptions& options = {});

// Steps 3-5 from given harmonic coordinates and visibility (e.g. visibility of several parts
// rasterised together, so that a part covered by another in the drawing is not seen there).
TexturedPart texture_part_from_visibility(const TriMesh& mesh, const Plane& plane,
                                          const std::vector<int>& mirror,
                                          const Eigen::MatrixX2d& harmonic_coords,
                                          const std::vector<std::uint8_t>& visible);

// Every part of a creature: harmonic maps per part, visibility of all parts together (in their
// current drawing-frame positions), then mirroring per part.
std::vector<TexturedPart> texture_parts(const std::vector<PartResult>& parts, int drawing_width,
                                        int drawing_height, const TexturePartOptions& options = {});

}  // namespace cs
