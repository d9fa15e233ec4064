// Paper 5.2: the depth of every part ("central" and "biased" positioning), then the user's
// depth_offset.
//
// In: the annotations and the parts as modelled (drawing frame, pixels; each part's symmetry
// plane through its pivot at Z = 0, no depth offset yet). Out: per part a translation along Z,
// the view direction, so that silhouettes stay on their outlines:
// - the root stays at Z = 0;
// - a part that intersects its parent stays (its plane already meets the parent);
// - otherwise (central positioning) the line through the centre of the two outlines' overlap
//   meets the parent; d is the mean depth of its first two crossings (nearest the viewer), and
//   the part moves until its plane passes through that point (z = d for a drawing-plane part);
// - a mirror_of pair (biased positioning): the near twin's plane passes through the first
//   crossing of the line through the centre of its overlap with the shared parent; the far
//   twin's plane through the first crossing on the other side of the parent's symmetry plane.
// Then every part moves by its depth_offset. A plane that contains the view direction (normal
// with |n.z| below min_normal_z) cannot be moved onto a point along Z; its pivot goes there.
// Last, a part that does not meet its parent is moved until it reaches touch_overlap_px into it:
// a depth_offset that pushed it off is pulled back; else it moves along the view to the parent's
// middle depth; else (outlines that do not overlap) toward the parent's centre. Each such move is
// a fallback in the placement.
#pragma once

#include "pipeline/build_creature.h"

#include <optional>
#include <string>
#include <vector>

namespace cs {

// PositionPartsOptions and PartPlacement are declared in build_creature.h, which carries them.
const char* to_string(PartPlacement::Rule rule);

// Parts are positioned in order, so a parent (always earlier) is placed before its children.
// `parts` are moved in place; the placements say how.
std::vector<PartPlacement> position_parts(const Annotations& annotations,
                                          std::vector<PartResult>& parts,
                                          const PositionPartsOptions& options = {});

// Moves a part by dz along Z: mesh, plane, pivot and constraint targets (targets are XY only).
void translate_part_along_z(PartResult& part, double dz);
// Moves a part by t (drawing frame): mesh, plane, pivot and constraint targets.
void translate_part(PartResult& part, const Eigen::Vector3d& t);

}  // namespace cs
