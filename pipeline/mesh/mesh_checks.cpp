#include "pipeline/mesh/mesh_checks.h"

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <numeric>

namespace cs {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<size_t>(x)] != x) {
    parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    x = parent[static_cast<size_t>(x)];
  }
  return x;
}

// A vertex is manifold when its incident faces form one fan (one cycle of shared edges).
bool vertex_fans_are_single(const TriMesh& mesh) {
  const int nv = static_cast<int>(mesh.V.rows());
  std::vector<std::vector<std::pair<int, int>>> wedges(static_cast<size_t>(nv));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      wedges[static_cast<size_t>(mesh.F(f, k))].emplace_back(mesh.F(f, (k + 1) % 3),
                                                             mesh.F(f, (k + 2) % 3));
  for (int v = 0; v < nv; ++v) {
    const auto& w = wedges[static_cast<size_t>(v)];
    if (w.empty()) continue;
    std::map<int, int> next;
    for (const auto& [a, b] : w) {
      if (next.count(a)) return false;
      next[a] = b;
    }
    int steps = 0, cur = w.front().first;
    do {
      auto it = next.find(cur);
      if (it == next.end()) return false;
      cur = it->second;
      ++steps;
    } while (cur != w.front().first && steps <= static_cast<int>(w.size()));
    if (steps != static_cast<int>(w.size())) return false;
  }
  return true;
}

}  // namespace

MeshChecks check_mesh(const TriMesh& mesh, const MeshCheckOptions& options) {
  MeshChecks out;
  out.vertices = static_cast<int>(mesh.V.rows());
  out.faces = static_cast<int>(mesh.F.rows());
  if (out.faces == 0) return out;

  std::map<std::pair<int, int>, int> directed;  // directed edge -> count
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{mesh.F(f, k), mesh.F(f, (k + 1) % 3)}];
  bool closed = true, oriented = true;
  for (const auto& [e, count] : directed) {
    const auto twin = directed.find({e.second, e.first});
    const int opposite = twin == directed.end() ? 0 : twin->second;
    if (count + opposite != 2) closed = false;
    if (count != 1 || opposite != 1) oriented = false;
  }
  out.closed = closed;
  out.consistently_oriented = closed && oriented;
  out.manifold = closed && vertex_fans_are_single(mesh);

  std::vector<int> parent(static_cast<size_t>(out.vertices));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(static_cast<size_t>(out.vertices), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      used[static_cast<size_t>(mesh.F(f, k))] = 1;
      const int a = find_root(parent, mesh.F(f, k)), b = find_root(parent, mesh.F(f, (k + 1) % 3));
      if (a != b) parent[static_cast<size_t>(a)] = b;
    }
  for (int v = 0; v < out.vertices; ++v)
    if (used[static_cast<size_t>(v)] && find_root(parent, v) == v) ++out.components;

  double volume = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  out.volume = volume;

  if (options.count_self_intersections) {
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> vi;
    vi.reserve(static_cast<size_t>(out.vertices));
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      vi.push_back(sm.add_vertex(Kernel::Point_3(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2))));
    long long degenerate_or_unadded = 0;
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const auto face =
          sm.add_face(vi[static_cast<size_t>(mesh.F(f, 0))], vi[static_cast<size_t>(mesh.F(f, 1))],
                      vi[static_cast<size_t>(mesh.F(f, 2))]);
      if (face == SurfaceMesh::null_face()) ++degenerate_or_unadded;
    }
    if (degenerate_or_unadded > 0) {
      // Not a valid halfedge structure: report it as intersecting rather than guess.
      out.self_intersections = degenerate_or_unadded;
      out.manifold = false;
    } else {
      std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
      CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
      out.self_intersections = static_cast<long long>(pairs.size());
    }
  }
  return out;
}

bool is_valid_solid(const MeshChecks& c) {
  return c.closed && c.manifold && c.self_intersections == 0 && c.volume > 0;
}

bool is_one_clean_solid(const MeshChecks& c) {
  return is_valid_solid(c) && c.consistently_oriented && c.components == 1;
}

}  // namespace cs
