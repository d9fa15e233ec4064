// Generated ground truth for the whole-creature accuracy run and benchmark: a four-legged creature
// of spheroids (body, head, two mirror_of pairs of legs, tail), each with a known symmetry plane,
// seen from an oblique view, with the drawing and the annotations a careful user would make.
//
// The creature is posed in its own frame (x forward, y up, z its left-right axis, pixels), turned
// by `yaw_deg` about y and tilted by `pitch_deg` about x, and projected orthographically along Z
// into a width x height drawing. Depths follow the paper's positioning rules (section 5.2) as
// pipeline/assembly/position_parts.h states them, so that a build from the outlines alone can
// reproduce them: the body (root) at Z = 0; the head and the tail, whose planes through their
// junction centres at Z = 0 already meet the body, stay there; each near leg's plane passes
// through the body's front surface on the line through the centre of its junction, and each far
// leg's through the first crossing behind the body's symmetry plane. No depth_offset is needed.
#pragma once

#include "pipeline/build_creature.h"
#include "pipeline/io/annotations.h"
#include "tests/pipeline/modeling/ground_truth.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cs::testing {

struct CreatureOptions {
  double yaw_deg = 40;    // turn of the creature about its up axis
  double pitch_deg = 20;  // tilt toward the viewer (seen a little from above)
  int width = 1024, height = 768;
  int truth_rings = 64, truth_segments = 128;  // resolution of each true part's mesh
  bool ears = true;  // a mirror_of pair of ears on the head; without them the creature has 7 parts
};

struct TruthPart {
  std::string name;
  Spheroid shape;  // drawing frame, pixels; `normal` is the symmetry-plane normal, z >= 0
  TriMesh mesh;    // spheroid_mesh(shape)
  PartPlacement::Rule rule = PartPlacement::Rule::kRoot;  // the rule that placed it
};

struct GroundTruthCreature {
  std::vector<TruthPart> parts;  // creation order, as in `annotations`
  Annotations annotations;       // validated by the contract's parser (image coordinates)
  cv::Mat drawing;               // CV_8UC3 BGR, width x height: flat colours, far parts first
  std::string error;             // empty on success (e.g. an outline left the image)
  bool ok() const { return error.empty(); }
};

GroundTruthCreature ground_truth_creature(const CreatureOptions& options = {});

// The true solid: the CGAL union (cs::union_parts) of the true parts, without remeshing or
// smoothing. Empty mesh when the union fails.
TriMesh ground_truth_solid(const GroundTruthCreature& creature);

}  // namespace cs::testing
