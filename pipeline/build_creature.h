// The pipeline from annotations to the creature's parts (paper sections 4.1-4.2 per part).
//
// In: validated annotations (image coordinates). Out: per part, the modelled closed mesh in the
// drawing frame (X = u, Y = H - v, Z toward the viewer, pixels), its symmetry plane and what it
// honours, each part positioned in depth against its parent (pipeline/assembly/position_parts.h);
// or the stage and part at which building failed.
#pragma once

#include "pipeline/io/annotations.h"
#include "pipeline/mesh/mesh_checks.h"
#include "pipeline/modeling/auto_orientation.h"
#include "pipeline/modeling/model_part.h"
#include "pipeline/modeling/part_fallbacks.h"

#include <optional>
#include <string>
#include <vector>

namespace cs {

struct PositionPartsOptions {
  double min_normal_z = 0.05;  // see pipeline/assembly/position_parts.h
  // A part whose plane is its parent's (within coplanar_deg) shares it: moved along Z onto it.
  // false: the paper's rules alone (it stays where it meets the parent, else central).
  bool share_parent_plane = true;
  double coplanar_deg = 0.5;
  double touch_overlap_px = 2.0;  // how far a part pulled back to its parent reaches into it
  int touch_bisections = 14;
};

struct PartPlacement {
  enum class Rule {
    kRoot,
    kCoplanar,
    kIntersecting,
    kCentral,
    kBiasedNear,
    kBiasedFar,
    kNoOverlap
  };
  Rule rule = Rule::kRoot;
  double dz = 0.0;                        // translation along Z, depth_offset included
  std::optional<Eigen::Vector3d> anchor;  // the point the plane was moved through
  // A twin whose surface anchor left it apart from its parent, put at the parent's middle depth.
  bool biased_fallback = false;
  // Repairs of the depth: a depth_offset that pushed the part off its parent, pulled back until
  // they overlap; a part the rules left apart from its parent, moved until they overlap.
  std::vector<std::string> fallbacks;
};

struct BuildOptions {
  ModelPartOptions modeling;
  AutoOrientationOptions auto_orientation;
  PositionPartsOptions positioning;
};

struct PartResult {
  std::string name;
  TriMesh mesh;  // drawing frame
  Plane plane;
  SymmetryOrientation orientation;
  bool orientation_estimated = false;  // "auto"
  double auto_asymmetry_px = 0.0;
  std::optional<std::string> mirrored_from;
  MeshChecks checks;  // of `mesh` (a translation by depth_offset changes none of them)
  // What texturing needs from the modelling (drawing frame; vertex indices into `mesh`):
  std::vector<int> mirror;  // #V: the vertex's mirror partner across `plane` (itself on the seam)
  std::vector<ProjectionConstraint> constraints;  // silhouette, landmark and midline constraints
  std::vector<int> silhouette_vertices;           // the seam/rim vertices on the outline
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  int silhouette_constraints = 0;
  int landmark_constraints = 0;
  int midline_constraints = 0;
  std::vector<PartFallback> fallbacks;  // the repairs that made it a valid solid, in order
  std::vector<std::string> warnings;
};

struct CreatureBuild {
  std::vector<PartResult> parts;  // positioned (paper 5.2), depth_offset applied
  std::vector<PartPlacement> placements;
  std::vector<std::string> warnings;
  std::string error;         // empty on success
  std::string failed_stage;  // e.g. "model"
  bool ok() const { return error.empty(); }
};

// Image point (u, v) to the drawing frame (X, Y).
inline Eigen::Vector2d to_drawing_frame(const Eigen::Vector2d& uv, int image_height) {
  return {uv.x(), static_cast<double>(image_height) - uv.y()};
}

// The modelling input of one part (drawing frame), given the already-modelled earlier parts
// (for inherited orientations and junctions).
PartInput part_input(const Annotations& annotations, int index,
                     const std::vector<PartResult>& done);

CreatureBuild build_creature(const Annotations& annotations, const BuildOptions& options = {});

}  // namespace cs
