#include "pipeline/modeling/model_part.h"

#include "pipeline/core/polygon.h"
#include "pipeline/modeling/concurrent_pair.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace cs {
namespace {

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Point at arc-length fraction f of an open polyline.
Eigen::Vector2d polyline_point(const std::vector<Eigen::Vector2d>& line, double f) {
  double total = 0;
  for (size_t i = 0; i + 1 < line.size(); ++i) total += (line[i + 1] - line[i]).norm();
  double s = std::clamp(f, 0.0, 1.0) * total;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const double len = (line[i + 1] - line[i]).norm();
    if (s <= len || i + 2 == line.size()) {
      const double t = len > 0 ? std::clamp(s / len, 0.0, 1.0) : 0.0;
      return line[i] + t * (line[i + 1] - line[i]);
    }
    s -= len;
  }
  return line.back();
}

// At angle 0 the base shape is the result and the symmetry curve is the outline.
bool in_drawing_plane(const SymmetryOrientation& o) { return std::abs(o.angle_rad) < 1e-9; }

std::vector<ProjectionConstraint> seam_constraints(const SymmetricPartMesh& topo) {
  std::vector<ProjectionConstraint> c;
  c.reserve(static_cast<size_t>(topo.num_seam));
  for (int s = 0; s < topo.num_seam; ++s) c.push_back({s, topo.domain.row(s).transpose()});
  return c;
}

}  // namespace

Eigen::MatrixX3d initial_inflation(const SymmetricPartMesh& topo, double plane_z,
                                   const InflationOptions& options) {
  const int ns = topo.num_seam, n = ns + topo.num_side;
  const double height_scale = options.height_scale > 0 ? options.height_scale : 1.0;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int i = ns; i < n; ++i) {
    const Eigen::Vector2d p = topo.domain.row(i);
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < ns; ++s)
      best = std::min(best, segment_distance(p, topo.domain.row(s), topo.domain.row((s + 1) % ns)));
    d[i] = best;
  }
  // Height: the upper envelope of the inscribed balls centred on the domain vertices,
  // max_j sqrt(d_j^2 - |p_i - p_j|^2); owner[i] is the ball that attains it.
  std::vector<int> by_radius(static_cast<size_t>(n - ns));
  for (int i = ns; i < n; ++i) by_radius[static_cast<size_t>(i - ns)] = i;
  std::sort(by_radius.begin(), by_radius.end(), [&](int a, int b) { return d[a] > d[b]; });
  std::vector<int> owner(static_cast<size_t>(n), -1);
  Eigen::MatrixX3d V(n, 3);
  for (int i = 0; i < n; ++i) V.row(i) << topo.domain(i, 0), topo.domain(i, 1), plane_z;
  for (int i = ns; i < n; ++i) {
    const Eigen::Vector2d p = topo.domain.row(i);
    double best2 = d[i] * d[i];
    owner[static_cast<size_t>(i)] = i;
    for (int j : by_radius) {
      if (d[j] * d[j] <= best2) break;  // no smaller ball can rise higher
      const double h2 = d[j] * d[j] - (topo.domain.row(j).transpose() - p).squaredNorm();
      if (h2 > best2) {
        best2 = h2;
        owner[static_cast<size_t>(i)] = j;
      }
    }
    V(i, 2) = plane_z + height_scale * std::sqrt(best2);
  }

  // Tangential relaxation on the union of balls: the lifted planar triangulation is stretched
  // near the outline, where the surface is steep. Moving each vertex to its neighbours' centroid
  // and back onto the ball that owns it makes the triangles nearly equilateral in 3D, which the
  // Laplacian and edge-length terms of the optimisation assume.
  // Flat, contiguous copies for the sweeps: front neighbours (a front vertex's neighbours are
  // front or seam), ball centres and positions.
  const auto& nbrs = topo.neighbors;
  auto side_index = [&](int v) { return topo.is_back(v) ? v - topo.num_side : v; };
  std::vector<int> first(static_cast<size_t>(n + 1), 0), front;
  front.reserve(static_cast<size_t>(6 * n));
  for (int i = 0; i < n; ++i) {
    for (int w : nbrs[static_cast<size_t>(i)])
      if (!topo.is_back(w)) front.push_back(side_index(w));
    first[static_cast<size_t>(i + 1)] = static_cast<int>(front.size());
  }
  std::vector<Eigen::Vector3d> P(static_cast<size_t>(n)), centre(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    P[static_cast<size_t>(i)] = V.row(i).transpose();
    centre[static_cast<size_t>(i)] = Eigen::Vector3d(topo.domain(i, 0), topo.domain(i, 1), plane_z);
  }
  // Gauss-Seidel sweeps with over-relaxation: in-place updates converge several times faster
  // than Jacobi sweeps on this diffusion-like problem.
  for (int iter = 0; iter < options.relaxation_iterations; ++iter) {
    for (int i = ns; i < n; ++i) {
      const int* nb = front.data() + first[static_cast<size_t>(i)];
      const int count = first[static_cast<size_t>(i + 1)] - first[static_cast<size_t>(i)];
      if (count == 0) continue;
      Eigen::Vector3d q = Eigen::Vector3d::Zero();
      for (int k = 0; k < count; ++k) q += P[static_cast<size_t>(nb[k])];
      Eigen::Vector3d& pi = P[static_cast<size_t>(i)];
      q = pi + options.over_relaxation * (q / count - pi);
      // The balls live in the unscaled frame: the surface is their envelope stretched in Z.
      if (height_scale != 1.0) q.z() = plane_z + (q.z() - plane_z) / height_scale;
      // The ball that contains q most deeply, among the owners of the vertex and its neighbours
      // (a ball already considered cannot win again: ties keep the first).
      int best_ball = owner[static_cast<size_t>(i)];
      double best_depth = -std::numeric_limits<double>::infinity();
      int seen[16];
      int num_seen = 0;
      auto consider = [&](int j) {
        if (j < ns) return;
        for (int k = 0; k < num_seen; ++k)
          if (seen[k] == j) return;
        if (num_seen < 16) seen[num_seen++] = j;
        const double depth = d[j] - (q - centre[static_cast<size_t>(j)]).norm();
        if (depth > best_depth) {
          best_depth = depth;
          best_ball = j;
        }
      };
      consider(owner[static_cast<size_t>(i)]);
      for (int w : nbrs[static_cast<size_t>(i)])
        consider(owner[static_cast<size_t>(side_index(w))]);
      const Eigen::Vector3d& c = centre[static_cast<size_t>(best_ball)];
      Eigen::Vector3d r = q - c;
      if (r.z() < 0) r.z() = 0;
      const double len = r.norm();
      if (len <= 0) continue;
      pi = c + d[best_ball] * r / len;
      if (height_scale != 1.0) pi.z() = plane_z + height_scale * (pi.z() - plane_z);
      owner[static_cast<size_t>(i)] = best_ball;
    }
  }
  for (int i = 0; i < n; ++i) V.row(i) = P[static_cast<size_t>(i)].transpose();
  Eigen::MatrixX3d full(topo.num_vertices(), 3);
  full.topRows(n) = V;
  for (int f = 0; f < topo.num_side; ++f) {
    const int v = ns + f;
    full.row(v + topo.num_side) << V(v, 0), V(v, 1), 2 * plane_z - V(v, 2);
  }
  return full;
}

double thickness_depth_scale(double k, double exponent) {
  return k > 0 && std::isfinite(k) ? std::pow(k, exponent) : 1.0;
}

PartModeler::PartModeler(const ModelPartOptions& options) : options_(options) {}

int PartModeler::factorization_count() const {
  return solver_ ? solver_->factorization_count() : 0;
}

int PartModeler::update_count() const { return solver_ ? solver_->update_count() : 0; }

int PartModeler::analysis_count() const { return solver_ ? solver_->analysis_count() : 0; }

bool PartModeler::build(const PartInput& input) {
  input_ = input;
  error_.clear();
  model_ = PartModel{};
  solver_.reset();
  topology_.reset();

  outline_ccw_ = input.outline;
  if (polygon::signed_area(outline_ccw_) < 0)
    std::reverse(outline_ccw_.begin(), outline_ccw_.end());
  const OutlineTriangulation tri = triangulate_outline(outline_ccw_, options_.triangulation);
  if (!tri.ok()) {
    error_ = tri.error.empty() ? "outline could not be triangulated" : tri.error;
    return false;
  }
  topology_ = std::make_unique<SymmetricPartMesh>(make_symmetric_mesh(tri));
  const SymmetricPartMesh& topo = *topology_;
  const Eigen::Vector2d c = polygon::centroid(outline_ccw_);
  pivot_ = input.pivot.value_or(Eigen::Vector3d(c.x(), c.y(), 0.0));
  FiberMeshOptions fm = options_.fibermesh;
  fm.thickness = input.thickness;
  // Base shape: symmetry plane z = pivot.z, the outline as symmetry curve. Its inflation and the
  // solver's set-up (Eq. 1 factorisation) need only the topology: one on each thread.
  InflationOptions inflation = options_.inflation;
  inflation.height_scale *=
      thickness_depth_scale(input.thickness, options_.thickness_depth_exponent);
  Eigen::MatrixX3d V;
  run_concurrently(
      fm.concurrency, [&] { solver_ = std::make_unique<SymmetricFiberMeshSolver>(topo, fm); },
      [&] { V = initial_inflation(topo, pivot_.z(), inflation); });
  if (solver_->failed()) {
    error_ = "could not factorise the part's Laplacian";
    return false;
  }
  if (options_.inflation_only) return keep_inflation(V);

  double perimeter = 0;
  for (size_t i = 0; i < outline_ccw_.size(); ++i)
    perimeter += (outline_ccw_[(i + 1) % outline_ccw_.size()] - outline_ccw_[i]).norm();
  const int count =
      std::max(8, static_cast<int>(std::lround(options_.sample_ratio * topology_->num_seam)));
  samples_ = resample_closed_polygon(outline_ccw_, perimeter / count);

  Plane base_plane;
  base_plane.offset = -pivot_.z();
  solver_->set_plane(base_plane);
  solver_->set_reference_shape(V);
  solver_->set_constraints(seam_constraints(topo));
  // Exact outline targets matter only when the base shape is the result (angle 0).
  const bool rotated = !in_drawing_plane(input.orientation);
  base_V_ = solver_->solve(V, 0, rotated ? 0 : -1);
  if (solver_->failed() || !base_V_.allFinite()) {
    error_ = "the base shape optimisation failed";
    return false;
  }
  if (!orient(input.orientation, oriented_V_, model_.silhouette_constraints)) return false;
  return refine(options_.fit_iterations, options_.fibermesh.iterations);
}

bool PartModeler::keep_inflation(const Eigen::MatrixX3d& V) {
  input_.orientation.angle_rad = 0.0;
  input_.landmarks.clear();
  input_.midline.clear();
  model_.plane = symmetry_plane(input_.orientation, pivot_);
  model_.mesh = {V, topology_->F};
  model_.silhouette_constraints = seam_constraints(*topology_);
  model_.active_constraints = model_.silhouette_constraints;
  base_V_ = oriented_V_ = V;
  return true;
}

bool PartModeler::orient(const SymmetryOrientation& o, Eigen::MatrixX3d& V,
                         std::vector<ProjectionConstraint>& silhouette) {
  model_.plane = symmetry_plane(o, pivot_);
  solver_->set_plane(model_.plane);
  if (in_drawing_plane(o)) {
    V = base_V_;
    silhouette = seam_constraints(*topology_);
    return true;
  }
  V = (symmetry_rotation(o, pivot_) * base_V_.transpose()).transpose();
  return match_silhouette(V, silhouette);
}

bool PartModeler::match_silhouette(const Eigen::MatrixX3d& V,
                                   std::vector<ProjectionConstraint>& silhouette) {
  const SilhouetteMatch match = match_outline_to_silhouette(
      {V, topology_->F}, samples_, options_.matching, &topology_->neighbors);
  if (!match.ok()) {
    error_ = "silhouette matching failed: " + match.error;
    return false;
  }
  silhouette.clear();
  silhouette.reserve(match.vertices.size());
  for (size_t k = 0; k < match.vertices.size(); ++k)
    silhouette.push_back({match.vertices[k], samples_[k]});
  return true;
}

void PartModeler::apply_landmark_targets(
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& lm, bool reselect) {
  const TriMesh current{model_.mesh.V, topology_->F};
  if (reselect) model_.landmark_vertices.clear();
  model_.landmark_constraints.clear();
  for (size_t i = 0; i < lm.size(); ++i) {
    SymmetricLandmarkSolution s;
    if (reselect) {
      s = solve_symmetric_landmarks(current, topology_->mirror, model_.plane, lm[i].first,
                                    lm[i].second, options_.landmarks);
      if (!s.ok()) {
        model_.warnings.push_back("landmark pair " + std::to_string(i) + " found no vertex pair");
        continue;
      }
      model_.landmark_vertices.emplace_back(s.vertex_first, s.vertex_second);
    } else {
      if (i >= model_.landmark_vertices.size()) break;
      const auto [a, b] = model_.landmark_vertices[i];
      s = solve_symmetric_landmarks_for_pair(current, model_.plane, a, b, lm[i].first, lm[i].second,
                                             options_.landmarks);
    }
    model_.landmark_constraints.push_back({s.vertex_first, s.position_first.head<2>()});
    model_.landmark_constraints.push_back({s.vertex_second, s.position_second.head<2>()});
  }
}

void PartModeler::apply_midline_targets(bool reselect) {
  model_.midline_constraints.clear();
  const auto& m = input_.midline;
  if (m.size() < 2) return;
  if (!midline_applies()) {
    if (reselect)
      model_.warnings.push_back("midline ignored: at angle 0 the symmetry curve is the outline");
    return;
  }
  const Eigen::MatrixX3d& V = model_.mesh.V;
  const int ns = topology_->num_seam;
  if (reselect) {
    auto nearest = [&](const Eigen::Vector2d& p) {
      int arg = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int s = 0; s < ns; ++s) {
        const double d = (V.row(s).head<2>().transpose() - p).squaredNorm();
        if (d < best) {
          best = d;
          arg = s;
        }
      }
      return arg;
    };
    const int i0 = nearest(m.front()), i1 = nearest(m.back());
    midline_arc_.clear();
    if (i0 == i1) {
      model_.warnings.push_back("midline end points meet the same symmetry-curve vertex; ignored");
      return;
    }
    // The near half of the symmetry curve is the arc between the end points closer to the viewer.
    std::vector<int> fwd, bwd;
    for (int s = i0;; s = (s + 1) % ns) {
      fwd.push_back(s);
      if (s == i1) break;
    }
    for (int s = i0;; s = (s + ns - 1) % ns) {
      bwd.push_back(s);
      if (s == i1) break;
    }
    auto mean_z = [&](const std::vector<int>& arc) {
      double z = 0;
      for (int s : arc) z += V(s, 2);
      return z / static_cast<double>(arc.size());
    };
    midline_arc_ = mean_z(fwd) >= mean_z(bwd) ? fwd : bwd;
  }
  if (midline_arc_.size() < 2) return;
  // Targets by projected arc length: the arc's drawing-plane spacing is kept along the midline.
  std::vector<double> cum(midline_arc_.size(), 0.0);
  for (size_t i = 1; i < midline_arc_.size(); ++i)
    cum[i] = cum[i - 1] +
             (V.row(midline_arc_[i]).head<2>() - V.row(midline_arc_[i - 1]).head<2>()).norm();
  // The arc's end vertices sit on the silhouette, where the outline already places them.
  for (size_t i = 1; i + 1 < midline_arc_.size(); ++i)
    model_.midline_constraints.push_back(
        {midline_arc_[i], polyline_point(m, cum.back() > 0 ? cum[i] / cum.back() : 0.0)});
}

void PartModeler::reserve_landmark_coupling() {
  // The landmark vertices are chosen after the fit, near where they lie on the rotated base
  // shape: reserving those vertices and their neighbours lets the refinement reuse the fit's
  // symbolic analysis.
  std::vector<int> reserve;
  const TriMesh rotated{oriented_V_, topology_->F};
  for (const auto& [first, second] : input_.landmarks) {
    const SymmetricLandmarkSolution s = solve_symmetric_landmarks(
        rotated, topology_->mirror, model_.plane, first, second, options_.landmarks);
    if (!s.ok()) continue;
    for (int v : {s.vertex_first, s.vertex_second}) {
      reserve.push_back(v);
      for (int w : topology_->neighbors[static_cast<size_t>(v)]) reserve.push_back(w);
    }
  }
  solver_->reserve_coupling(reserve);
}

std::vector<ProjectionConstraint> PartModeler::merged_constraints(bool with_refinements) const {
  // Later kinds override earlier ones on the same vertex. A vertex and its mirror partner share
  // their unknowns, so both may carry targets only when these are mirror images (a landmark
  // pair); otherwise the later kind, or else the first constraint, wins.
  struct Entry {
    Eigen::Vector2d target;
    int priority;
    int pair;  // landmark pair index, -1 otherwise
  };
  std::map<int, Entry> merged;
  auto add = [&](const std::vector<ProjectionConstraint>& list, int priority, bool pairs) {
    for (size_t k = 0; k < list.size(); ++k) {
      const int v = list[k].vertex;
      const int w = topology_->mirror[static_cast<size_t>(v)];
      const int pair = pairs ? static_cast<int>(k / 2) : -1;
      if (w != v) {
        auto twin = merged.find(w);
        if (twin != merged.end() && !(pair >= 0 && twin->second.pair == pair)) {
          if (twin->second.priority >= priority) continue;
          merged.erase(twin);
        }
      }
      merged[v] = {list[k].target, priority, pair};
    }
  };
  add(model_.silhouette_constraints, 0, false);
  if (with_refinements) {
    add(model_.landmark_constraints, 1, true);
    add(model_.midline_constraints, 2, false);
  }
  std::vector<ProjectionConstraint> all;
  all.reserve(merged.size());
  for (const auto& [v, e] : merged) all.push_back({v, e.target});
  return all;
}

bool PartModeler::midline_applies() const {
  return input_.midline.size() >= 2 &&
         std::abs(input_.orientation.angle_rad) >= options_.min_midline_angle_deg * M_PI / 180.0;
}

bool PartModeler::solve_refined(const Eigen::MatrixX3d& start, int iterations,
                                int multiplier_steps) {
  model_.active_constraints = merged_constraints(true);
  // alpha_c counts the outline's constraints only: the refinements reuse the fit's factors.
  solver_->set_constraints(model_.active_constraints,
                           static_cast<int>(model_.silhouette_constraints.size()));
  model_.mesh.V = solver_->solve(start, iterations, multiplier_steps);
  model_.mesh.F = topology_->F;
  if (solver_->failed() || !model_.mesh.V.allFinite()) {
    error_ = "the part optimisation failed";
    return false;
  }
  return true;
}

bool PartModeler::refine(int fit_iterations, int refine_iterations) {
  const bool rotated = !in_drawing_plane(input_.orientation);
  model_.mesh.F = topology_->F;
  model_.active_constraints = model_.silhouette_constraints;
  if (rotated) {
    // Fit the rotated base shape to the outline first: landmark pairs and the near half of the
    // symmetry curve are then chosen on a surface that already matches the drawing.
    model_.landmark_constraints.clear();
    model_.midline_constraints.clear();
    // When landmarks or a midline follow, this fit is an intermediate shape: skip the extra
    // multiplier steps that make its projections exact.
    const bool refinements_follow = !input_.landmarks.empty() || midline_applies();
    reserve_landmark_coupling();
    if (!solve_refined(oriented_V_, fit_iterations, refinements_follow ? 0 : -1)) return false;
  } else {
    model_.mesh.V = oriented_V_;  // the base shape is already optimised for its constraints
  }
  apply_landmark_targets(input_.landmarks, true);
  apply_midline_targets(true);
  if (model_.landmark_constraints.empty() && model_.midline_constraints.empty()) return true;
  if (!solve_refined(model_.mesh.V, refine_iterations)) return false;
  // Further rounds re-match the outline to the optimised silhouette.
  for (int round = 1; rotated && round < options_.silhouette_rounds; ++round) {
    std::vector<ProjectionConstraint> next;
    if (!match_silhouette(model_.mesh.V, next)) return false;
    bool same = next.size() == model_.silhouette_constraints.size();
    for (size_t k = 0; same && k < next.size(); ++k)
      same = next[k].vertex == model_.silhouette_constraints[k].vertex;
    if (same) break;
    model_.silhouette_constraints = std::move(next);
    if (!solve_refined(model_.mesh.V)) return false;
  }
  return true;
}

bool PartModeler::move_landmarks(
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& landmarks) {
  if (!solver_ || landmarks.size() != input_.landmarks.size()) return false;
  input_.landmarks = landmarks;
  apply_landmark_targets(landmarks, false);
  apply_midline_targets(false);
  return solve_refined(model_.mesh.V, options_.interactive_iterations,
                       options_.interactive_multiplier_steps);
}

bool PartModeler::move_midline(const std::vector<Eigen::Vector2d>& midline) {
  if (!solver_ || midline.size() < 2 || midline_arc_.empty()) return false;
  input_.midline = midline;
  apply_landmark_targets(input_.landmarks, false);
  apply_midline_targets(false);
  return solve_refined(model_.mesh.V, options_.interactive_iterations,
                       options_.interactive_multiplier_steps);
}

bool PartModeler::set_orientation(const SymmetryOrientation& orientation) {
  if (!solver_) return false;
  input_.orientation = orientation;
  model_.warnings.clear();
  if (!orient(orientation, oriented_V_, model_.silhouette_constraints)) return false;
  // The finger is still on the plane: fewer alternations; build() gives the full result.
  return refine(options_.interactive_rotation_iterations, options_.interactive_rotation_iterations);
}

namespace {

// x + (s - 1) (dir . (x - pivot)) dir for each row: a stretch by s along the horizontal `dir`.
Eigen::MatrixX3d stretched(const Eigen::MatrixX3d& V, const Eigen::Vector3d& pivot,
                           const Eigen::Vector3d& dir, double s) {
  Eigen::MatrixX3d out = V;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d x = V.row(i).transpose();
    out.row(i) = (x + (s - 1) * dir.dot(x - pivot) * dir).transpose();
  }
  return out;
}

}  // namespace

double PartModeler::outline_stretch(const SymmetryOrientation& o) const {
  if (!solver_ || in_drawing_plane(o)) return 1.0;
  const Eigen::Vector2d d2 = o.direction.normalized();
  const Eigen::Vector3d dir(d2.x(), d2.y(), 0.0);
  double lo_o = std::numeric_limits<double>::infinity(), hi_o = -lo_o;
  for (const auto& p : outline_ccw_) {
    lo_o = std::min(lo_o, p.dot(d2));
    hi_o = std::max(hi_o, p.dot(d2));
  }
  const Eigen::Isometry3d R = symmetry_rotation(o, pivot_);
  // Extent along dir of the stretched, turned base: increasing in s; bisection on
  // [0.5, 1 / cos a] (clamped) for the outline's extent.
  auto extent = [&](double s) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index i = 0; i < base_V_.rows(); ++i) {
      const Eigen::Vector3d x = base_V_.row(i).transpose();
      const double u = dir.dot(R * (x + (s - 1) * dir.dot(x - pivot_) * dir));
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    return hi - lo;
  };
  const double target = hi_o - lo_o;
  double lo = 0.5, hi = 1.0 / std::max(std::cos(o.angle_rad), 0.1);
  if (extent(hi) <= target) return hi;
  if (extent(lo) >= target) return lo;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (extent(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::optional<TriMesh> PartModeler::oriented_base(const SymmetryOrientation& orientation,
                                                  bool stretch_to_outline) {
  if (!solver_) return std::nullopt;
  Eigen::MatrixX3d V;
  std::vector<ProjectionConstraint> silhouette;
  if (stretch_to_outline && !in_drawing_plane(orientation)) {
    const double s = outline_stretch(orientation);
    const Eigen::Vector2d d2 = orientation.direction.normalized();
    const Eigen::MatrixX3d unstretched = base_V_;
    base_V_ = stretched(base_V_, pivot_, Eigen::Vector3d(d2.x(), d2.y(), 0.0), s);
    const bool ok = orient(orientation, V, silhouette);
    base_V_ = unstretched;
    if (!ok) return std::nullopt;
  } else if (!orient(orientation, V, silhouette)) {
    return std::nullopt;
  }
  if (!in_drawing_plane(orientation)) {
    std::swap(model_.silhouette_constraints, silhouette);
    solver_->set_constraints(merged_constraints(false));
    std::swap(model_.silhouette_constraints, silhouette);
    V = solver_->solve(V);
  }
  return TriMesh{V, topology_->F};
}

}  // namespace cs
