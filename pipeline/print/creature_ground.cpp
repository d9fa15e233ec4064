#include "pipeline/print/creature_ground.h"

#include "pipeline/print/stability.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cs {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Two unit vectors completing `u` to a right-handed orthonormal frame.
void complete_frame(const Eigen::Vector3d& u, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d seed =
      std::abs(u.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  e1 = seed.cross(u).normalized();
  e2 = u.cross(e1);
}

// `count` directions spread evenly over the cone of half-angle `cone` (radians) around `axis`.
std::vector<Eigen::Vector3d> cone_directions(const Eigen::Vector3d& axis, double cone, int count) {
  Eigen::Vector3d a, b;
  complete_frame(axis, a, b);
  std::vector<Eigen::Vector3d> out{axis};
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double cos_t = 1.0 - (1.0 - std::cos(cone)) * (i + 0.5) / count;
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = golden * i;
    out.push_back((cos_t * axis + sin_t * (std::cos(phi) * a + std::sin(phi) * b)).normalized());
  }
  return out;
}

struct Candidate {
  Eigen::Vector3d up;
  double tipping = -90, score = -1e300;
  int contacts = 0;
};

// The tipping angle (degrees) of `creature` stood on `up`, h = V * up its heights, with the
// vertices within `depth` of the lowest point touching the plate; how many touch goes to
// `contacts`.
double tipping_on_ground_deg(const TriMesh& creature, const Eigen::Vector3d& centre,
                             const Eigen::Vector3d& up, const Eigen::VectorXd& h, double depth,
                             int& contacts) {
  Eigen::Vector3d e1, e2;
  complete_frame(up, e1, e2);
  const double ground = h.minCoeff();
  std::vector<Eigen::Vector2d> touching;
  for (Eigen::Index i = 0; i < h.size(); ++i)
    if (h(i) <= ground + depth) {
      const Eigen::Vector3d p = creature.V.row(i);
      touching.emplace_back(p.dot(e1), p.dot(e2));
    }
  contacts = static_cast<int>(touching.size());
  const Eigen::Vector3d c(centre.dot(e1), centre.dot(e2), centre.dot(up));
  return tipping_angle_deg(convex_hull_2d(touching), c, ground + depth);
}

Candidate best_of(const TriMesh& creature, const Eigen::Vector3d& centre,
                  const std::vector<Eigen::Vector3d>& dirs, double depth_share,
                  const CreatureGroundOptions& options) {
  const Eigen::Vector3d drawing_up = options.drawing_up.normalized();
  Candidate best;
  for (const Eigen::Vector3d& u : dirs) {
    const Eigen::VectorXd h = creature.V * u;
    const double depth = depth_share * (h.maxCoeff() - h.minCoeff());
    Candidate c;
    c.up = u;
    c.tipping = tipping_on_ground_deg(creature, centre, u, h, depth, c.contacts);
    const double lean = std::acos(std::clamp(u.dot(drawing_up), -1.0, 1.0)) / kDeg;
    c.score = std::min(c.tipping, options.enough_tipping_deg) - options.upright_weight * lean;
    if (c.score > best.score) best = c;
  }
  return best;
}

}  // namespace

CreatureGround find_creature_ground(const TriMesh& creature, const CreatureGroundOptions& options) {
  CreatureGround out;
  if (creature.V.rows() == 0 || creature.F.rows() == 0) return out;
  const Eigen::Vector3d centre = solid_mass(creature.V, creature.F).centre;
  const Eigen::Vector3d drawing_up = options.drawing_up.normalized();
  const Candidate coarse =
      best_of(creature, centre,
              cone_directions(drawing_up, options.search_cone_deg * kDeg, options.directions),
              options.contact_depth_share, options);
  // A finer spiral around the best, at the coarse spiral's spacing.
  const double spacing = std::sqrt(2.0 * (1.0 - std::cos(options.search_cone_deg * kDeg)) /
                                   std::max(1, options.directions));
  std::vector<Eigen::Vector3d> fine = cone_directions(coarse.up, 1.5 * spacing, 200);
  fine.push_back(coarse.up);
  Candidate best = best_of(creature, centre, fine, options.contact_depth_share, options);
  if (coarse.score > best.score) best = coarse;
  out.up = best.up;
  out.tipping_angle_deg = best.tipping;
  out.lean_deg = std::acos(std::clamp(best.up.dot(drawing_up), -1.0, 1.0)) / kDeg;
  out.contact_vertices = best.contacts;
  return out;
}

}  // namespace cs
