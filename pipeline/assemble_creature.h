// From positioned parts to one textured solid (paper 4.3 and 5.2): per-part texture coordinates
// into the drawing, texture transfer between mirror twins, then the union.
//
// In: the annotations, the drawing (CV_8UC3 BGR) and the positioned parts of build_creature
// (drawing frame, pixels). Out: one closed mesh in the drawing frame with its texture atlas
// (cs::TexturedMesh, ill-textured faces flagged for inpainting) and the part each face came
// from; or the stage and parts that failed.
#pragma once

#include "pipeline/assembly/twin_texture_transfer.h"
#include "pipeline/assembly/union_parts.h"
#include "pipeline/build_creature.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/texture/texture_atlas.h"
#include "pipeline/texture/texture_part.h"

#include <string>
#include <utility>
#include <vector>

namespace cs {

struct AssembleOptions {
  TexturePartOptions texture;
  TwinTransferOptions twin_transfer;
  UnionPartsOptions union_parts;
  TextureAtlasOptions atlas;
};

struct AssembledCreature {
  TexturedMesh textured;       // drawing frame; ill_textured set
  TextureAtlasLayout atlas;    // where the drawing's crop and the room for inpainting lie
  std::vector<int> face_part;  // #F
  MeshChecks checks;           // of `mesh`
  bool smoothed = false;
  double texture_ms = 0, union_ms = 0, smooth_ms = 0;
  std::vector<std::string> warnings;
  // Repairs that let the union join a part.
  struct Fallback {
    std::string part, step;
    bool weakens_annotation = false;  // the part moved off its outline by more than a hair
  };
  std::vector<Fallback> part_fallbacks;
  std::string error;  // empty on success
  std::vector<std::string> parts_involved;
  bool ok() const { return error.empty(); }
};

AssembledCreature assemble_creature(const Annotations& annotations, const cv::Mat& drawing,
                                    const CreatureBuild& built,
                                    const AssembleOptions& options = {});

}  // namespace cs
