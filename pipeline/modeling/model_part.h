// Paper 4.1-4.2: modelling one body part from its annotations.
//
// In (drawing frame, pixels): the outline, the symmetry orientation, landmark pairs, the midline
// and the thickness k. Out: a closed, manifold, exactly mirror-symmetric triangle mesh whose
// silhouette projects onto the outline, with its symmetry plane and the constraints it honours.
//
// Steps: quality triangulation of the outline; mirrored two-sided mesh; base shape at angle 0
// (FiberMesh inflation, the outline as symmetry curve); rotation of the base shape into the
// symmetry plane about the axis through the pivot; HMM matching of the outline to the rotated
// silhouette (projection constraints B); symmetric landmarks (Eq. 10) and midline constraints;
// FiberMesh re-optimisation with exact symmetry.
//
// PartModeler keeps the triangulation, the base shape and the factorisations, so that moving a
// landmark or the midline (targets only) and rotating the plane reuse what they can.
#pragma once

#include "pipeline/modeling/fibermesh_solver.h"
#include "pipeline/modeling/silhouette_matching.h"
#include "pipeline/modeling/symmetric_landmarks.h"
#include "pipeline/modeling/symmetric_mesh.h"
#include "pipeline/modeling/symmetry_plane.h"
#include "pipeline/modeling/triangulate_outline.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cs {

struct PartInput {
  std::vector<Eigen::Vector2d> outline;  // drawing frame, closed, either orientation
  SymmetryOrientation orientation;
  std::optional<Eigen::Vector3d> pivot;  // rotation centre; default: outline centroid at Z = 0
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> landmarks;  // drawing frame
  std::vector<Eigen::Vector2d> midline;  // drawing frame; empty when absent
  double thickness = 1.0;                // k
};

struct InflationOptions {
  int relaxation_iterations = 100;  // Gauss-Seidel sweeps along the surface
  double over_relaxation = 1.6;
  // Depth of the inflated base relative to the inscribed balls (1: round cross-sections). The
  // balls are stretched by it along Z and the relaxation runs on the stretched envelope.
  double height_scale = 1.0;
};

struct ModelPartOptions {
  TriangulateOutlineOptions triangulation;
  InflationOptions inflation;
  FiberMeshOptions fibermesh;
  SilhouetteMatchingOptions matching;
  SymmetricLandmarkOptions landmarks;
  double sample_ratio = 0.8;  // outline samples matched per symmetry-curve vertex
  int silhouette_rounds = 1;  // match -> optimise rounds after a rotation
  int fit_iterations = 5;     // fitting the rotated base to the outline, before refinements
  double min_midline_angle_deg = 1.0;  // below it the midline is the outline itself
  // The thickness k also sets the base shape's depth: height_scale = k^exponent (see
  // thickness_depth_scale). 0 leaves k to alpha_c alone, as in the paper, where it barely acts.
  double thickness_depth_exponent = 0.65;
  // Alternations after a landmark or midline move: the shape starts from the converged one.
  int interactive_iterations = 2;
  int interactive_multiplier_steps = 3;     // the constraint offsets carry over from the last solve
  int interactive_rotation_iterations = 3;  // per solve while the plane is being turned
  // The last resort of the fallback ladder (part_fallbacks.h): the base inflation as it is, in
  // the drawing plane (angle 0), with no optimisation and no symmetry terms. With no relaxation
  // it is a height field over the outline's triangulation and its mirror image: a valid solid.
  bool inflation_only = false;
};

struct PartModel {
  TriMesh mesh;  // drawing frame
  Plane plane;
  std::vector<ProjectionConstraint> silhouette_constraints;
  std::vector<ProjectionConstraint> landmark_constraints;
  std::vector<ProjectionConstraint> midline_constraints;
  std::vector<std::pair<int, int>> landmark_vertices;
  // What the optimisation enforced: the three kinds merged, a vertex and its mirror partner
  // constrained together only by a landmark pair (their targets are mirror images).
  std::vector<ProjectionConstraint> active_constraints;
  std::vector<std::string> warnings;
};

// Initial inflation of the base shape, before optimisation (drawing frame, symmetry plane
// z = plane_z): the upper envelope of the balls inscribed in the outline and centred on the
// domain's vertices (exact for discs and capsules, a rounded union of medial balls elsewhere),
// with the vertices relaxed along that surface into nearly equilateral triangles. #V x 3.
Eigen::MatrixX3d initial_inflation(const SymmetricPartMesh& topology, double plane_z,
                                   const InflationOptions& options = {});

// The thickness slider's depth factor for the base shape: k^exponent (1 at k = 1, and for k <= 0
// or not finite). Why: E_c and E_e both take their targets from the current shape, so the
// optimisation keeps the depth of the shape it starts from, whatever alpha_c = k #E / #B is; the
// paper's weight alone moves the depth by only +-4 % over k = 0.25 .. 4 (docs/modeling.md).
double thickness_depth_scale(double k, double exponent = 0.65);

class PartModeler {
 public:
  explicit PartModeler(const ModelPartOptions& options = {});

  // Full build from scratch. Returns false with error() set when the outline cannot be modelled.
  bool build(const PartInput& input);
  // Moves landmark targets (same pairs in the same order): reuses the factorisation.
  bool move_landmarks(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks);
  // Moves the midline's points (same end points region): reuses the factorisation.
  bool move_midline(const std::vector<Eigen::Vector2d>& midline);
  // Rotates the plane: re-rotates the cached base shape, re-matches and re-optimises.
  bool set_orientation(const SymmetryOrientation& orientation);

  // The base shape rotated into `orientation` and fitted to the outline, without landmark or
  // midline refinement (used to estimate the orientation from landmarks).
  // With `stretch_to_outline` the base is first stretched along the direction of P(n), so that
  // turned into the plane it spans the outline along that direction: a part seen at angle a
  // shows its symmetry-plane section foreshortened by cos a plus its projected thickness, and the
  // base inflated from the outline itself is too short in the plane (its far side too shallow).
  std::optional<TriMesh> oriented_base(const SymmetryOrientation& orientation,
                                       bool stretch_to_outline = false);
  // The stretch factor along P(n) that the above applies (1 at angle 0).
  double outline_stretch(const SymmetryOrientation& orientation) const;

  const PartModel& model() const { return model_; }
  const SymmetricPartMesh& topology() const { return *topology_; }
  const std::string& error() const { return error_; }
  const Eigen::Vector3d& pivot() const { return pivot_; }
  int factorization_count() const;
  int update_count() const;    // constraint-set changes absorbed by rank-one terms
  int analysis_count() const;  // symbolic analyses of the coupled system (a subset of the above)

 private:
  bool keep_inflation(const Eigen::MatrixX3d& V);  // options_.inflation_only
  bool orient(const SymmetryOrientation& orientation, Eigen::MatrixX3d& V,
              std::vector<ProjectionConstraint>& silhouette);
  bool midline_applies() const;  // a midline is given and the plane is off the drawing plane
  bool match_silhouette(const Eigen::MatrixX3d& V, std::vector<ProjectionConstraint>& silhouette);
  bool refine(int fit_iterations, int refine_iterations);
  void apply_landmark_targets(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& lm,
                              bool reselect);
  void apply_midline_targets(bool reselect);
  void reserve_landmark_coupling();
  std::vector<ProjectionConstraint> merged_constraints(bool with_refinements) const;
  bool solve_refined(const Eigen::MatrixX3d& start, int iterations = 0, int multiplier_steps = -1);

  ModelPartOptions options_;
  PartInput input_;
  std::string error_;
  std::unique_ptr<SymmetricPartMesh> topology_;
  std::unique_ptr<SymmetricFiberMeshSolver> solver_;
  std::vector<Eigen::Vector2d> outline_ccw_;
  std::vector<Eigen::Vector2d> samples_;
  Eigen::Vector3d pivot_ = Eigen::Vector3d::Zero();
  Eigen::MatrixX3d base_V_;
  Eigen::MatrixX3d oriented_V_;
  std::vector<int> midline_arc_;
  PartModel model_;
};

}  // namespace cs
