#include "tests/pipeline/assembly/twin_fixtures.h"

#include "pipeline/modeling/model_part.h"
#include "pipeline/modeling/symmetric_mesh.h"
#include "pipeline/modeling/triangulate_outline.h"

#include <cmath>

namespace cs::testing {
namespace {

std::vector<Eigen::Vector2d> chaikin(std::vector<Eigen::Vector2d> p, int rounds) {
  for (int r = 0; r < rounds; ++r) {
    std::vector<Eigen::Vector2d> q;
    for (size_t k = 0; k < p.size(); ++k) {
      const Eigen::Vector2d a = p[k], b = p[(k + 1) % p.size()];
      q.push_back(0.75 * a + 0.25 * b);
      q.push_back(0.25 * a + 0.75 * b);
    }
    p = std::move(q);
  }
  return p;
}

}  // namespace

std::vector<Eigen::Vector2d> leg_outline(int rounds) {
  return chaikin({{400, 600},
                  {340, 600},
                  {345, 480},
                  {350, 430},
                  {345, 425},
                  {400, 425},
                  {440, 422},
                  {440, 445},
                  {405, 455},
                  {400, 520}},
                 rounds);
}

std::vector<Eigen::Vector2d> tube_outline(int rounds) {
  return chaikin({{300, 600}, {240, 600}, {246, 500}, {250, 420}, {290, 420}, {294, 500}}, rounds);
}

Eigen::Vector2d drawing_coords_of(const Eigen::Vector3d& p) {
  return {p.x() + 0.4 * p.z(), p.y() + 0.2 * p.z()};
}

TwinSide make_twin(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& junction,
                   int target_triangles) {
  TriangulateOutlineOptions tri_options;
  tri_options.target_triangles = target_triangles;
  const OutlineTriangulation tri = triangulate_outline(outline, tri_options);
  const SymmetricPartMesh topo = make_symmetric_mesh(tri);
  TwinSide side;
  side.mesh.V = initial_inflation(topo, 0.0);
  side.mesh.F = topo.F;
  side.mirror = topo.mirror;
  side.drawing_coords.resize(side.mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < side.mesh.V.rows(); ++v)
    side.drawing_coords.row(v) = drawing_coords_of(side.mesh.V.row(v).transpose());
  side.junction = junction;
  return side;
}

TwinSide warped_copy(const TwinSide& side,
                     const std::function<Eigen::Vector3d(Eigen::Vector3d)>& warp) {
  TwinSide out = side;
  for (Eigen::Index v = 0; v < out.mesh.V.rows(); ++v)
    out.mesh.V.row(v) = warp(side.mesh.V.row(v).transpose());
  out.junction = warp(Eigen::Vector3d(side.junction.x(), side.junction.y(), 0)).head<2>();
  return out;
}

Eigen::Vector3d Similarity::apply(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d xy = scale * (Eigen::Rotation2Dd(angle) * p.head<2>()) + offset;
  return {xy.x(), xy.y(), scale * p.z()};
}

Eigen::Vector3d Similarity::inverse(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d xy = Eigen::Rotation2Dd(-angle) * ((p.head<2>() - offset) / scale);
  return {xy.x(), xy.y(), p.z() / scale};
}

}  // namespace cs::testing
