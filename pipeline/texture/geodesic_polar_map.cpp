#include "pipeline/texture/geodesic_polar_map.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <queue>

namespace cs {

SurfaceTopology surface_topology(const TriMesh& mesh) {
  SurfaceTopology t;
  const int nv = static_cast<int>(mesh.V.rows());
  t.vertex_neighbors = vertex_neighbors(mesh.F, nv);
  t.vertex_faces.assign(static_cast<size_t>(nv), {});
  for (int f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) t.vertex_faces[mesh.F(f, k)].push_back(f);
  vertex_normals_and_areas(mesh.V, mesh.F, t.normals, t.vertex_areas);
  t.mean_edge = mean_edge_length(mesh.V, mesh.F);
  return t;
}

GeodesicDisc geodesic_polar_map(const TriMesh& mesh, const SurfaceTopology& topology, int center,
                                double radius) {
  GeodesicDisc disc;
  disc.center = center;
  disc.radius = radius;
  const auto& V = mesh.V;
  // Scratch: local index per mesh vertex, reset before returning (one per thread).
  thread_local std::vector<int> local;
  if (local.size() != static_cast<size_t>(V.rows()))
    local.assign(static_cast<size_t>(V.rows()), -1);

  const double limit = radius + 1.5 * topology.mean_edge;  // whole faces across the rim
  struct Node {
    double dist;
    int parent;  // local index, -1 for the centre
    bool done;
    Eigen::Vector3d e1;  // transported tangent axis
  };
  std::vector<Node> nodes;
  std::vector<int> order;  // local ids in finalisation order
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  auto node_of = [&](int v) {
    if (local[v] < 0) {
      local[v] = static_cast<int>(disc.vertices.size());
      disc.vertices.push_back(v);
      nodes.push_back({1e300, -1, false, Eigen::Vector3d::Zero()});
    }
    return local[v];
  };
  const int c = node_of(center);
  nodes[c].dist = 0;
  {
    const Eigen::Vector3d n = topology.normals.row(center);
    Eigen::Vector3d e = Eigen::Vector3d::UnitX();
    if (!topology.vertex_neighbors[center].empty())
      e = V.row(topology.vertex_neighbors[center].front()) - V.row(center);
    e -= e.dot(n) * n;
    if (e.norm() < 1e-12) e = n.unitOrthogonal();
    nodes[c].e1 = e.normalized();
  }
  disc.coords.push_back(Eigen::Vector2f::Zero());
  heap.emplace(0.0, c);
  while (!heap.empty()) {
    const auto [d, q] = heap.top();
    heap.pop();
    if (nodes[q].done || d > nodes[q].dist) continue;
    nodes[q].done = true;
    order.push_back(q);
    const int vq = disc.vertices[q];
    if (nodes[q].parent >= 0) {
      // Transport the parent's frame onto q's tangent plane.
      const Eigen::Vector3d nq = topology.normals.row(vq);
      const Eigen::Vector3d e1 = nodes[nodes[q].parent].e1;
      Eigen::Vector3d e = e1 - e1.dot(nq) * nq;
      nodes[q].e1 =
          e.norm() > 1e-12 ? Eigen::Vector3d(e.normalized()) : Eigen::Vector3d(nq.unitOrthogonal());
    }
    // Relax the neighbours with the exponential-map estimate U(w) = U(q) + log_q(w) (in q's
    // frame) and its length as the distance: closer to the geodesic than summed edge lengths.
    const Eigen::Vector3d nq = topology.normals.row(vq);
    const Eigen::Vector3d e1 = nodes[q].e1, e2 = nq.cross(e1);
    for (int w : topology.vertex_neighbors[vq]) {
      const Eigen::Vector3d delta = V.row(w) - V.row(vq);
      Eigen::Vector3d tangent = delta - delta.dot(nq) * nq;
      const double tn = tangent.norm();
      if (tn > 1e-15) tangent *= delta.norm() / tn;
      const Eigen::Vector2f u =
          disc.coords[q] +
          Eigen::Vector2f(static_cast<float>(tangent.dot(e1)), static_cast<float>(tangent.dot(e2)));
      const double nd = std::max(static_cast<double>(u.norm()), d);
      if (nd > limit) continue;
      const int lw = node_of(w);
      if (static_cast<int>(disc.coords.size()) <= lw)
        disc.coords.push_back(Eigen::Vector2f::Zero());
      if (nodes[lw].done || nd >= nodes[lw].dist) continue;
      nodes[lw].dist = nd;
      nodes[lw].parent = q;
      disc.coords[lw] = u;
      heap.emplace(nd, lw);
    }
  }
  // Keep only finalised vertices (all are, since every pushed node is popped), then faces.
  for (int q : order) {
    for (int f : topology.vertex_faces[disc.vertices[q]]) {
      const int a = local[mesh.F(f, 0)], b = local[mesh.F(f, 1)], cc = local[mesh.F(f, 2)];
      if (a < 0 || b < 0 || cc < 0) continue;
      if (q != std::min({a, b, cc})) continue;  // each face once: from its lowest local vertex
      disc.faces.emplace_back(a, b, cc);
      disc.face_ids.push_back(f);
    }
  }
  for (int v : disc.vertices) local[v] = -1;
  return disc;
}

}  // namespace cs
