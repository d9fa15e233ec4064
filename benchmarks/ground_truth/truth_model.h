// Ground-truth creatures for the geometry benchmark (issue #12), made independently of the
// modelling method: the Spot cow (public domain, ../shared/testdata/spot) cut into its parts, and
// quadrupeds built in code from swept tubes that are not spheroids (tapered bent legs, a curled
// tail, a head with a snout, ears thinner than they are wide, a head turned by a few degrees).
//
// Model frame: x across the body (the symmetry plane is x = 0 for every part but a turned head
// and its ears), y up, z forward. Units are the model's own; the benchmark scales each view.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/core/plane.h"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cs::ground_truth {

struct TruthPart {
  std::string name;
  TriMesh mesh;                            // closed, outward, model frame
  int parent = -1;                         // index, -1 for the body (the truth's root)
  std::optional<std::string> far_twin_of;  // name of the near twin (the +x side's part)
  Plane plane;                             // its symmetry plane, model frame
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> landmarks;  // symmetric pairs
  bool is_head = false;
};

struct TruthModel {
  std::string name;
  bool held_out = false;  // kept out of every tuning decision; reported separately
  std::vector<TruthPart> parts;
  TriMesh whole;  // the creature's surface, model frame
};

struct QuadrupedShape {
  std::string name = "quadruped";
  double body_length = 1.0, body_width = 0.42, body_height = 0.5;
  double leg_length = 0.55, leg_radius = 0.075, knee_bend = 0.07;
  double neck_length = 0.32, head_radius = 0.16, snout_length = 0.24;
  double tail_curl_deg = 270, tail_radius = 0.15;
  double ear_length = 0.17, ear_width = 0.06, ear_thickness = 0.014;
  double head_turn_deg = 4.0;  // about the vertical axis through the neck's top
};

TruthModel quadruped(const QuadrupedShape& shape, bool held_out);

// Spot cut into head, body, four legs and tail by planes, each cut capped; the children reach
// into their parent by a little, as a person traces the hidden top of a leg. nullopt when the
// file cannot be read.
std::optional<TruthModel> spot(const std::filesystem::path& obj);

// A closed tube swept along `centre` (at least 2 points): elliptical sections with semi-axes
// a(s) along `across` (made perpendicular to the path) and b(s) along the third axis, s in
// [0, 1] the arc-length share; both ends rounded to a point.
TriMesh swept_tube(const std::vector<Eigen::Vector3d>& centre, const Eigen::Vector3d& across,
                   const std::vector<std::pair<double, double>>& semi_axes, int rings = 48,
                   int segments = 32);

}  // namespace cs::ground_truth
