#include "pipeline/texture/geodesic_polar_map.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>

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

namespace {

// Per-thread scratch: local index per mesh vertex (-1 outside the disc), reset after each use.
std::vector<int>& local_index(int num_vertices) {
  thread_local std::vector<int> local;
  if (local.size() != static_cast<size_t>(num_vertices))
    local.assign(static_cast<size_t>(num_vertices), -1);
  return local;
}

// Faces whose three corners are in the disc (local[] holds the disc's local indices), each once.
void collect_faces(const TriMesh& mesh, const SurfaceTopology& topology,
                   const std::vector<int>& local, GeodesicDisc& disc) {
  disc.faces.clear();
  disc.face_ids.clear();
  disc.faces.reserve(2 * disc.vertices.size());
  disc.face_ids.reserve(2 * disc.vertices.size());
  for (int q = 0; q < static_cast<int>(disc.vertices.size()); ++q) {
    for (int f : topology.vertex_faces[disc.vertices[q]]) {
      const int a = local[mesh.F(f, 0)], b = local[mesh.F(f, 1)], c = local[mesh.F(f, 2)];
      if (a < 0 || b < 0 || c < 0) continue;
      if (q != std::min({a, b, c})) continue;  // each face once: from its lowest local vertex
      disc.faces.emplace_back(a, b, c);
      disc.face_ids.push_back(f);
    }
  }
}

}  // namespace

GeodesicDisc geodesic_polar_map(const TriMesh& mesh, const SurfaceTopology& topology, int center,
                                double radius, bool with_faces) {
  GeodesicDisc disc;
  disc.center = center;
  disc.radius = radius;
  const auto& V = mesh.V;
  std::vector<int>& local = local_index(static_cast<int>(V.rows()));

  const double limit = radius + 1.5 * topology.mean_edge;  // whole faces across the rim
  struct Node {
    double dist;
    int parent;  // discovery index, -1 for the centre
    bool done;
    Eigen::Vector2f u;   // GPC
    Eigen::Vector3d e1;  // transported tangent axis
  };
  // Scratch reused across calls on this thread. Discovery order indexes `nodes`; the disc's
  // vertices come out in finalisation order (nondecreasing distance).
  thread_local std::vector<Node> nodes;
  thread_local std::vector<int> discovered;  // mesh vertex per discovery index
  thread_local std::vector<int> order;       // discovery indices in finalisation order
  using Item = std::pair<double, int>;
  thread_local std::vector<Item> heap;
  nodes.clear();
  discovered.clear();
  order.clear();
  heap.clear();
  auto node_of = [&](int v) {
    if (local[v] < 0) {
      local[v] = static_cast<int>(discovered.size());
      discovered.push_back(v);
      nodes.push_back({1e300, -1, false, Eigen::Vector2f::Zero(), Eigen::Vector3d::Zero()});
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
  const auto later = std::greater<Item>();
  heap.emplace_back(0.0, c);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [d, q] = heap.back();
    heap.pop_back();
    if (nodes[q].done || d > nodes[q].dist) continue;
    nodes[q].done = true;
    order.push_back(q);
    const int vq = discovered[q];
    const Eigen::Vector3d nq = topology.normals.row(vq);
    if (nodes[q].parent >= 0) {
      // Transport the parent's frame onto q's tangent plane.
      const Eigen::Vector3d e1 = nodes[nodes[q].parent].e1;
      Eigen::Vector3d e = e1 - e1.dot(nq) * nq;
      nodes[q].e1 =
          e.norm() > 1e-12 ? Eigen::Vector3d(e.normalized()) : Eigen::Vector3d(nq.unitOrthogonal());
    }
    // Relax the neighbours with the exponential-map estimate U(w) = U(q) + log_q(w) (in q's
    // frame) and its length as the distance: closer to the geodesic than summed edge lengths.
    const Eigen::Vector3d e1 = nodes[q].e1, e2 = nq.cross(e1);
    const Eigen::Vector3d pq = V.row(vq);
    const Eigen::Vector2f uq = nodes[q].u;
    for (int w : topology.vertex_neighbors[vq]) {
      const int lw0 = local[w];
      if (lw0 >= 0 && nodes[lw0].done) continue;
      const Eigen::Vector3d delta = Eigen::Vector3d(V.row(w)) - pq;
      Eigen::Vector3d tangent = delta - delta.dot(nq) * nq;
      const double tn = tangent.norm();
      if (tn > 1e-15) tangent *= delta.norm() / tn;
      const Eigen::Vector2f u = uq + Eigen::Vector2f(static_cast<float>(tangent.dot(e1)),
                                                     static_cast<float>(tangent.dot(e2)));
      const double nd = std::max(static_cast<double>(u.norm()), d);
      if (nd > limit) continue;
      const int lw = node_of(w);
      if (nd >= nodes[lw].dist) continue;
      nodes[lw].dist = nd;
      nodes[lw].parent = q;
      nodes[lw].u = u;
      heap.emplace_back(nd, lw);
      std::push_heap(heap.begin(), heap.end(), later);
    }
  }
  // Every discovered node was pushed (a node is discovered only with a distance within the
  // limit), so every one is finalised: renumber in finalisation order.
  disc.vertices.reserve(order.size());
  disc.coords.reserve(order.size());
  disc.distances.reserve(order.size());
  for (int q : order) {
    local[discovered[q]] = static_cast<int>(disc.vertices.size());
    disc.vertices.push_back(discovered[q]);
    disc.coords.push_back(nodes[q].u);
    disc.distances.push_back(static_cast<float>(nodes[q].dist));
  }
  if (with_faces) collect_faces(mesh, topology, local, disc);
  for (int v : discovered) local[v] = -1;
  return disc;
}

GeodesicDisc truncate_disc(const GeodesicDisc& disc, const TriMesh& mesh,
                           const SurfaceTopology& topology, double radius) {
  GeodesicDisc out;
  out.center = disc.center;
  out.radius = radius;
  const float limit = static_cast<float>(radius + 1.5 * topology.mean_edge);
  const size_t count =
      static_cast<size_t>(std::upper_bound(disc.distances.begin(), disc.distances.end(), limit) -
                          disc.distances.begin());
  out.vertices.assign(disc.vertices.begin(), disc.vertices.begin() + count);
  out.coords.assign(disc.coords.begin(), disc.coords.begin() + count);
  out.distances.assign(disc.distances.begin(), disc.distances.begin() + count);
  std::vector<int>& local = local_index(static_cast<int>(mesh.V.rows()));
  for (size_t i = 0; i < count; ++i) local[out.vertices[i]] = static_cast<int>(i);
  collect_faces(mesh, topology, local, out);
  for (int v : out.vertices) local[v] = -1;
  return out;
}

}  // namespace cs
