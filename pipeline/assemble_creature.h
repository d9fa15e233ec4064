// From positioned parts to one textured solid (paper 4.3 and 5.2): per-part texture coordinates
// into the drawing, texture transfer between mirror twins, then the union.
//
// In: the annotations, the drawing's size and the positioned parts of build_creature (drawing
// frame, pixels). Out: one closed mesh in the drawing frame with per-vertex texture coordinates
// in the drawing's image frame (u right, v down, pixels), per-face ill-textured flags (the
// inpainting target) and the part each face came from; or the stage and parts that failed.
#pragma once

#include "pipeline/assembly/twin_texture_transfer.h"
#include "pipeline/assembly/union_parts.h"
#include "pipeline/build_creature.h"
#include "pipeline/mesh/mesh_checks.h"

#include <string>
#include <vector>

namespace cs {

struct AssembleOptions {
  TwinTransferOptions twin_transfer;
  UnionPartsOptions union_parts;
};

struct AssembledCreature {
  TriMesh mesh;                            // drawing frame
  Eigen::MatrixX2d image_coords;           // #V x 2, drawing image (u, v) pixels
  std::vector<std::uint8_t> ill_textured;  // #F
  std::vector<int> face_part;              // #F
  MeshChecks checks;                       // of `mesh`
  bool smoothed = false;
  double texture_ms = 0, union_ms = 0, smooth_ms = 0;
  std::vector<std::string> warnings;
  std::string error;  // empty on success
  std::vector<std::string> parts_involved;
  bool ok() const { return error.empty(); }
};

AssembledCreature assemble_creature(const Annotations& annotations, const CreatureBuild& built,
                                    const AssembleOptions& options = {});

}  // namespace cs
