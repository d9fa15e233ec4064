// Spot cut into its parts (truth_model.h): CGAL clipping by planes with the cuts capped.
#include "benchmarks/ground_truth/truth_model.h"

#include "pipeline/io/obj_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>

#include <limits>

namespace cs::ground_truth {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;
using Vec3 = Eigen::Vector3d;

Mesh to_mesh(const TriMesh& m) {
  Mesh out;
  std::vector<Mesh::Vertex_index> v;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    v.push_back(out.add_vertex(K::Point_3(m.V(i, 0), m.V(i, 1), m.V(i, 2))));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    out.add_face(v[static_cast<size_t>(m.F(f, 0))], v[static_cast<size_t>(m.F(f, 1))],
                 v[static_cast<size_t>(m.F(f, 2))]);
  return out;
}

TriMesh to_tri(Mesh& m) {
  PMP::triangulate_faces(m);
  m.collect_garbage();
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(m.number_of_vertices()), 3);
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  out.F.resize(static_cast<Eigen::Index>(m.number_of_faces()), 3);
  for (auto f : m.faces()) {
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      out.F(static_cast<Eigen::Index>(f.idx()), k++) = static_cast<int>(v.idx());
  }
  return out;
}

// The part of `m` where n . x + d <= 0 for every (n, d), capped.
TriMesh keep(const TriMesh& m, const std::vector<std::pair<Vec3, double>>& halfspaces) {
  Mesh mesh = to_mesh(m);
  for (const auto& [n, d] : halfspaces)
    PMP::clip(mesh, K::Plane_3(n.x(), n.y(), n.z(), d), CGAL::parameters::clip_volume(true));
  return to_tri(mesh);
}

// The vertex of `m` farthest along `direction` among those with x > 0, and its mirror image.
std::pair<Vec3, Vec3> mirror_pair(const TriMesh& m, const Vec3& direction) {
  double best = -std::numeric_limits<double>::infinity();
  Vec3 p = Vec3::Zero();
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Vec3 x = m.V.row(i);
    if (x.x() > 0 && x.dot(direction) > best) {
      best = x.dot(direction);
      p = x;
    }
  }
  return {p, Vec3(-p.x(), p.y(), p.z())};
}

}  // namespace

std::optional<TruthModel> spot(const std::filesystem::path& obj) {
  const auto read = read_obj(obj);
  if (!read) return std::nullopt;
  TruthModel model;
  model.name = "spot";
  // Spot faces -z; turned about y so that it faces +z like the other models (x stays across).
  TriMesh whole = read->mesh;
  whole.V.col(0) *= -1;
  whole.V.col(2) *= -1;
  model.whole = whole;
  // Cuts (in the turned frame): the head beyond the plane through the top of the neck and the
  // throat; legs below the belly, split front and back and left and right; the tail's hook.
  const Vec3 head_n = Vec3(0, -0.22, 0.289).cross(Vec3::UnitX()).normalized();
  const Vec3 neck_top(0, 0.32, -0.056);
  const double head_d = -head_n.dot(neck_top);  // head: head_n . x + head_d >= 0
  const double belly = -0.42, tail_z = -0.96, margin = 0.04;
  auto part_of = [&](std::string name, std::vector<std::pair<Vec3, double>> h, int parent) {
    TruthPart p;
    p.name = std::move(name);
    p.mesh = keep(whole, h);
    p.parent = parent;
    p.plane.normal = Vec3::UnitX();
    return p;
  };
  model.parts.push_back(
      part_of("body", {{head_n, head_d}, {-Vec3::UnitY(), belly}, {-Vec3::UnitZ(), tail_z}}, -1));
  TruthPart head = part_of("head", {{-head_n, -head_d - margin}}, 0);
  head.is_head = true;
  head.landmarks.push_back(mirror_pair(head.mesh, Vec3(1, 0.1, 0.2)));  // the ears' tips
  head.landmarks.push_back(mirror_pair(head.mesh, Vec3(0.3, 1, 0.1)));  // the horns' tips
  model.parts.push_back(head);
  const double split = -0.4;  // between the front legs (z > split) and the hind legs
  auto leg = [&](const char* name, double side, bool front) {
    return part_of(name,
                   {{Vec3::UnitY(), -(belly + margin)},
                    {Vec3(-side, 0, 0), 0.0},
                    {Vec3(0, 0, front ? -1.0 : 1.0), front ? split : -split}},
                   0);
  };
  model.parts.push_back(leg("leg_front", 1, true));
  TruthPart front_far = leg("leg_front_far", -1, true);
  front_far.far_twin_of = "leg_front";
  model.parts.push_back(front_far);
  model.parts.push_back(leg("leg_hind", 1, false));
  TruthPart hind_far = leg("leg_hind_far", -1, false);
  hind_far.far_twin_of = "leg_hind";
  model.parts.push_back(hind_far);
  model.parts.push_back(part_of("tail", {{Vec3::UnitZ(), -(tail_z + margin)}}, 0));
  return model;
}

}  // namespace cs::ground_truth
