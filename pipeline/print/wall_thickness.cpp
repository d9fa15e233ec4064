#include "pipeline/print/wall_thickness.h"

#include <Eigen/Geometry>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_segmentation/internal/SDF_calculation.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <queue>
#include <set>
#include <unordered_set>
#include <utility>

namespace cs {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using FacePair = std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>;

constexpr double kRobustMinAreaMm2 = 1.0;  // see robust_min_thickness_mm
constexpr double kRobustMinAreaShare = 0.01;
// A thin vertex is thickened to required * (1 + margin): the margin (0.012 mm at 1.2 mm, below
// a nozzle's precision) absorbs the shape diameter's scatter (~0.2 % on a cylinder), so one
// round usually does.
constexpr double kTargetMargin = 0.01;
constexpr int kMaxBackoffs = 4;    // halvings of folding offsets, then dropped
constexpr int kMaxFlowSteps = 16;  // see offset_positions
// An offset surface keeps its normals; the falloff tilts faces by atan(falloff_slope), 27 degrees
// at 0.5. A face turned much further from the input is folding over (a concave junction).
constexpr double kMaxTurn = 60.0 * M_PI / 180.0;
// A face on a convex tip (an ear apex, a snout) turns with the apex that the offset rounds: the
// faces beside a sharp tip end up facing along it. With 60 degrees there, the backoffs dropped
// most of a tip's offset and left it thin (the binder-jet pig's ears and toes); a folding tip
// still meets the self-intersection check. 160 degrees, not 180: a face that flips is a fold.
constexpr double kMaxTipTurn = 160.0 * M_PI / 180.0;
constexpr int kMaxDrops = 4;  // local drops of folding offsets, then the round goes

size_t idx(Eigen::Index i) { return static_cast<size_t>(i); }

std::string validate(const TriMesh& mesh) {
  if (mesh.V.rows() == 0 || mesh.F.rows() == 0) return "wall thickness: empty mesh";
  if (!mesh.V.allFinite()) return "wall thickness: non-finite vertex positions";
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows())
    return "wall thickness: face index out of range";
  return {};
}

// Vertex i of the result is vertex i of the mesh, face f is face f; nullopt when the faces do
// not form a valid halfedge structure (non-manifold or inconsistently oriented).
std::optional<SurfaceMesh> to_surface_mesh(const TriMesh& mesh) {
  SurfaceMesh sm;
  sm.reserve(static_cast<SurfaceMesh::size_type>(mesh.V.rows()),
             static_cast<SurfaceMesh::size_type>(3 * mesh.F.rows()),
             static_cast<SurfaceMesh::size_type>(mesh.F.rows()));
  std::vector<SurfaceMesh::Vertex_index> vi;
  vi.reserve(idx(mesh.V.rows()));
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    vi.push_back(sm.add_vertex(Kernel::Point_3(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2))));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (sm.add_face(vi[idx(mesh.F(f, 0))], vi[idx(mesh.F(f, 1))], vi[idx(mesh.F(f, 2))]) ==
        SurfaceMesh::null_face())
      return std::nullopt;
  return sm;
}

void set_positions(SurfaceMesh& sm, const Eigen::MatrixX3d& V) {
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    sm.point(SurfaceMesh::Vertex_index(static_cast<SurfaceMesh::size_type>(v))) =
        Kernel::Point_3(V(v, 0), V(v, 1), V(v, 2));
}

// CGAL::sdf_values measures every face of a mesh against that mesh. To re-measure only the faces
// a round moved, against the whole mesh, this uses the class sdf_values is built on (the same
// tree, rays and outlier rejection, so the values are sdf_values' raw ones exactly).
using VertexPointMap = SurfaceMesh::Property_map<SurfaceMesh::Vertex_index, Kernel::Point_3>;
using SdfCalculation = CGAL::internal::SDF_calculation<SurfaceMesh, VertexPointMap, Kernel, true>;

struct FaceValues {  // a writable property map from faces to t's entries
  Eigen::VectorXd* t;
  friend void put(const FaceValues& m, SurfaceMesh::Face_index f, double value) {
    (*m.t)(static_cast<Eigen::Index>(f.idx())) = value;
  }
};

// The thickness of `faces`, measured against the whole of sm, into t.
void measure(const SurfaceMesh& sm, const std::vector<SurfaceMesh::Face_index>& faces,
             const WallThicknessOptions& options, Eigen::VectorXd& t) {
  const SdfCalculation sdf(sm, sm.points(), false, true);
  const double cone = std::clamp(options.cone_angle, 1e-3, M_PI - 1e-3);
  const auto rays = static_cast<std::size_t>(std::max(1, options.rays));
  sdf.calculate_sdf_values(faces.begin(), faces.end(), cone, rays, FaceValues{&t});
}

Eigen::VectorXd face_sdf(const SurfaceMesh& sm, const WallThicknessOptions& options) {
  Eigen::VectorXd t =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(sm.number_of_faces()), -1);
  const std::vector<SurfaceMesh::Face_index> all(sm.faces().begin(), sm.faces().end());
  measure(sm, all, options, t);
  return t;
}

// Area-weighted mean of the incident faces' thickness; +infinity where none has a value.
Eigen::VectorXd vertex_thickness(const TriMesh& mesh, const Eigen::VectorXd& t) {
  const Eigen::VectorXd area = face_areas(mesh.V, mesh.F);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(mesh.V.rows()), w = sum;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (t(f) < 0) continue;
    for (int k = 0; k < 3; ++k) {
      sum(mesh.F(f, k)) += area(f) * t(f);
      w(mesh.F(f, k)) += area(f);
    }
  }
  Eigen::VectorXd tv(mesh.V.rows());
  for (Eigen::Index v = 0; v < tv.size(); ++v)
    tv(v) = w(v) > 0 ? sum(v) / w(v) : std::numeric_limits<double>::infinity();
  return tv;
}

Eigen::VectorXd face_required(const Eigen::MatrixX3i& F, const Eigen::VectorXd& required) {
  Eigen::VectorXd r(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    r(f) = std::max({required(F(f, 0)), required(F(f, 1)), required(F(f, 2))});
  return r;
}

Eigen::VectorXd deficits(const TriMesh& mesh, const Eigen::VectorXd& t,
                         const Eigen::VectorXd& required) {
  const Eigen::VectorXd tv = vertex_thickness(mesh, t);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(tv.size());
  for (Eigen::Index v = 0; v < tv.size(); ++v)
    if (tv(v) < required(v)) d(v) = required(v) * (1.0 + kTargetMargin) - tv(v);
  return d;
}

// Bounds the change of o along the edges out of `sources` to slope * length, raising the lower
// end (raise) or lowering the higher end (!raise), like a distance transform (Dijkstra).
void limit_slope(Eigen::VectorXd& o, const TriMesh& mesh, const std::vector<std::vector<int>>& nbrs,
                 const std::vector<int>& sources, double slope, bool raise) {
  const double sign = raise ? 1.0 : -1.0;  // the queue pops the largest sign * o first
  std::priority_queue<std::pair<double, int>> queue;
  for (int v : sources) queue.emplace(sign * o(v), v);
  while (!queue.empty()) {
    const auto [key, v] = queue.top();
    queue.pop();
    if (key != sign * o(v)) continue;  // stale entry
    for (int u : nbrs[idx(v)]) {
      const double bound = o(v) - sign * slope * (mesh.V.row(u) - mesh.V.row(v)).norm();
      if (sign * (bound - o(u)) > 0 && bound >= 0) {
        o(u) = bound;
        queue.emplace(sign * bound, u);
      }
    }
  }
}

// The thin vertices' own offsets spread into the surface as cones of falloff_slope mm per mm
// (the largest of them), then rounded by falloff_rings Jacobi smoothing steps inside that
// support; never below a vertex's own offset, never above the largest one, zero outside.
Eigen::VectorXd falloff(const Eigen::VectorXd& own, const TriMesh& mesh,
                        const std::vector<std::vector<int>>& nbrs,
                        const WallThicknessOptions& options) {
  Eigen::VectorXd o = own;
  std::vector<int> thin;
  for (Eigen::Index v = 0; v < o.size(); ++v)
    if (o(v) > 0) thin.push_back(static_cast<int>(v));
  limit_slope(o, mesh, nbrs, thin, std::max(options.falloff_slope, 1e-3), true);
  for (int step = 0; step < options.falloff_rings; ++step) {
    Eigen::VectorXd next = o;
    for (size_t v = 0; v < nbrs.size(); ++v) {
      const Eigen::Index vi = static_cast<Eigen::Index>(v);
      if (!(o(vi) > 0)) continue;
      double sum = o(vi);
      for (int u : nbrs[v]) sum += o(u);
      next(vi) = std::max(own(vi), sum / static_cast<double>(nbrs[v].size() + 1));
    }
    o = std::move(next);
  }
  return o;
}

// Moves the vertices of `mesh` by o along their outward normals, as a normal flow: in steps of
// at most half the shortest edge at a moving vertex (at most kMaxFlowSteps), the normals taken
// afresh each step, so that a crease or a tip turns with the surface instead of folding.
Eigen::MatrixX3d offset_positions(const TriMesh& mesh, const Eigen::VectorXd& o,
                                  const std::vector<std::vector<int>>& nbrs) {
  double shortest = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < o.size(); ++v)
    if (o(v) > 0)
      for (int u : nbrs[idx(v)])
        shortest = std::min(shortest, (mesh.V.row(u) - mesh.V.row(v)).norm());
  if (!std::isfinite(shortest)) return mesh.V;
  const int steps = std::clamp(
      static_cast<int>(std::ceil(o.maxCoeff() / std::max(0.5 * shortest, 1e-9))), 1, kMaxFlowSteps);
  Eigen::MatrixX3d V = mesh.V, N;
  Eigen::VectorXd vertex_area;
  for (int i = 0; i < steps; ++i) {
    vertex_normals_and_areas(V, mesh.F, N, vertex_area);
    for (Eigen::Index v = 0; v < o.size(); ++v)
      if (o(v) > 0) V.row(v) += (o(v) / steps) * N.row(v);
  }
  return V;
}

// The faces near the vertices with a positive offset: `update`, those with a vertex within
// `reach` of one (their thickness may change), and `near`, those within 2 reach (everything their
// rays can meet within reach, and every face a moved face can run into). From a grid of cells of
// size reach: `update` is the moved vertices' cells and their neighbours, `near` two cells out.
struct Region {
  std::vector<SurfaceMesh::Face_index> update, near;
};

Region region_near(const TriMesh& mesh, const Eigen::VectorXd& o, double reach) {
  auto cell = [&](Eigen::Index v, int dx, int dy, int dz) {
    const Eigen::Array3d c = (mesh.V.row(v).transpose().array() / reach).floor();
    return (static_cast<std::int64_t>(c.x()) + dx + (1 << 20)) +
           ((static_cast<std::int64_t>(c.y()) + dy + (1 << 20)) << 21) +
           ((static_cast<std::int64_t>(c.z()) + dz + (1 << 20)) << 42);
  };
  std::unordered_set<std::int64_t> update_cells, near_cells;
  for (Eigen::Index v = 0; v < o.size(); ++v) {
    if (!(o(v) > 0) || update_cells.count(cell(v, 0, 0, 0))) continue;
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          near_cells.insert(cell(v, dx, dy, dz));
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) <= 1)
            update_cells.insert(cell(v, dx, dy, dz));
        }
  }
  std::vector<char> in_update(idx(mesh.V.rows())), in_near(idx(mesh.V.rows()));
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const std::int64_t c = cell(v, 0, 0, 0);
    in_update[idx(v)] = update_cells.count(c) > 0;
    in_near[idx(v)] = near_cells.count(c) > 0;
  }
  Region r;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    bool u = false, n = false;
    for (int k = 0; k < 3; ++k) {
      u = u || in_update[idx(mesh.F(f, k))];
      n = n || in_near[idx(mesh.F(f, k))];
    }
    const SurfaceMesh::Face_index fi(static_cast<SurfaceMesh::size_type>(f));
    if (u) r.update.push_back(fi);
    if (n) r.near.push_back(fi);
  }
  return r;
}

// Faces of the input whose three vertices lie above their neighbours along the vertex normal (a
// positive discrete mean curvature): the convex surface of tips and limbs, not a crease.
std::vector<char> convex_faces(const TriMesh& mesh, const std::vector<std::vector<int>>& nbrs) {
  Eigen::MatrixX3d N;
  Eigen::VectorXd area;
  vertex_normals_and_areas(mesh.V, mesh.F, N, area);
  std::vector<char> convex_vertex(idx(mesh.V.rows()));
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    double height = 0;
    for (int u : nbrs[idx(v)]) height += (mesh.V.row(v) - mesh.V.row(u)).dot(N.row(v));
    convex_vertex[idx(v)] = height > 0;
  }
  std::vector<char> out(idx(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    out[idx(f)] = convex_vertex[idx(mesh.F(f, 0))] && convex_vertex[idx(mesh.F(f, 1))] &&
                  convex_vertex[idx(mesh.F(f, 2))];
  return out;
}

// What the thickening rounds share: the halfedge copy of the mesh being moved, the input's
// adjacency and face normals, the options and the warnings.
struct Thickening {
  SurfaceMesh sm;
  std::vector<std::vector<int>> nbrs;
  Eigen::MatrixX3d input_normals;
  Eigen::VectorXd face_required;  // the largest requirement of each face's vertices
  std::vector<char> convex_face;  // see convex_faces: these may turn up to kMaxTipTurn
  WallThicknessOptions options;
  double reach = 0;  // see Region
  std::vector<std::string>& warnings;
};

// `vertices` and their neighbours with o > 0.
std::vector<int> with_moved_neighbours(const std::vector<int>& vertices, const Eigen::VectorXd& o,
                                       const std::vector<std::vector<int>>& nbrs) {
  std::set<int> out(vertices.begin(), vertices.end());
  for (int v : vertices)
    for (int u : nbrs[idx(v)])
      if (o(u) > 0) out.insert(u);
  return {out.begin(), out.end()};
}

// Moved vertices (offset > 0) of the faces (of `faces`) that turned by more than kMaxTurn from
// the input or, when none did, that self-intersect, and their moved neighbours. Empty when no
// offending face moved (a flaw of the input is left alone).
std::vector<int> offending_vertices(const Thickening& th, const Eigen::MatrixX3i& F,
                                    const Eigen::MatrixX3d& V, const Eigen::VectorXd& o,
                                    const std::vector<SurfaceMesh::Face_index>& faces) {
  std::set<int> out;
  auto add_face = [&](Eigen::Index f) {
    for (int k = 0; k < 3; ++k)
      if (o(F(f, k)) > 0) out.insert(F(f, k));
  };
  const Eigen::MatrixX3d after = face_normals(V, F);
  for (const SurfaceMesh::Face_index f : faces) {
    const Eigen::Index fi = static_cast<Eigen::Index>(f.idx());
    const double limit = th.convex_face[idx(fi)] ? kMaxTipTurn : kMaxTurn;
    if (th.input_normals.row(fi).dot(after.row(fi)) < std::cos(limit)) add_face(fi);
  }
  if (out.empty()) {
    std::vector<FacePair> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(faces, th.sm, std::back_inserter(pairs));
    for (const auto& [a, b] : pairs) {
      add_face(static_cast<Eigen::Index>(a.idx()));
      add_face(static_cast<Eigen::Index>(b.idx()));
    }
  }
  return with_moved_neighbours({out.begin(), out.end()}, o, th.nbrs);
}

// Offsets `current` by o into th.sm. Where the offset folds faces over or makes the surface
// self-intersect, it halves the offsets there (the cut spread with the falloff slope)
// kMaxBackoffs times, then drops them there and two rings around, kMaxDrops times, and then
// gives up the round. Returns the positions kept (current.V when the round was given up).
Eigen::MatrixX3d guarded_offset(Thickening& th, const TriMesh& current, Eigen::VectorXd o,
                                const Region& region) {
  size_t reduced = 0, dropped = 0;
  for (int attempt = 0; attempt <= kMaxBackoffs + kMaxDrops; ++attempt) {
    const Eigen::MatrixX3d V = offset_positions(current, o, th.nbrs);
    set_positions(th.sm, V);
    std::vector<int> bad = offending_vertices(th, current.F, V, o, region.near);
    if (bad.empty()) {
      if (reduced > 0)
        th.warnings.push_back("wall thickness: reduced the offset of " + std::to_string(reduced) +
                              " vertices whose thickening folded the surface or made it "
                              "self-intersect");
      if (dropped > 0)
        th.warnings.push_back("wall thickness: gave up thickening " + std::to_string(dropped) +
                              " vertices whose thickening kept folding the surface");
      return V;
    }
    if (attempt < kMaxBackoffs) {
      if (attempt == 0) reduced = bad.size();
      for (int v : bad) o(v) *= 0.5;
    } else {
      for (int ring = 0; ring < 2; ++ring) bad = with_moved_neighbours(bad, o, th.nbrs);
      for (int v : bad) o(v) = 0;
      dropped += bad.size();
    }
    limit_slope(o, current, th.nbrs, bad, std::max(th.options.falloff_slope, 1e-3), false);
  }
  th.warnings.push_back("wall thickness: gave up a thickening round that kept folding the surface");
  set_positions(th.sm, current.V);
  return current.V;
}

// One thickening round of `current`, measured as t: offsets, then re-measures the faces near
// the moved ones. A round that lowers the robust minimum thickness (a grown part now facing a
// junction, or the end of a stick left as a knob) is undone. Returns whether it was kept.
bool thicken_round(Thickening& th, TriMesh& current, const Eigen::VectorXd& deficit,
                   Eigen::VectorXd& t) {
  const Eigen::VectorXd wanted = falloff(0.5 * deficit, current, th.nbrs, th.options);
  const Region region = region_near(current, wanted, th.reach);
  const Eigen::MatrixX3d V = guarded_offset(th, current, wanted, region);
  if (V == current.V) return false;
  Eigen::VectorXd measured = t;
  measure(th.sm, region.update, th.options, measured);
  const TriMesh moved{V, current.F};
  if (robust_min_thickness_mm(moved, measured) <
      (1.0 - kTargetMargin) * robust_min_thickness_mm(current, t)) {
    th.warnings.push_back("wall thickness: undid a thickening round that made a wall thinner");
    set_positions(th.sm, current.V);
    return false;
  }
  current.V = V;
  t = std::move(measured);
  return true;
}

}  // namespace

Eigen::VectorXd local_thickness_mm(const TriMesh& mesh, const WallThicknessOptions& options) {
  if (!validate(mesh).empty()) return {};
  std::optional<SurfaceMesh> sm = to_surface_mesh(mesh);
  if (!sm) return {};
  return face_sdf(*sm, options);
}

double robust_min_thickness_mm(const TriMesh& mesh, const Eigen::VectorXd& face_thickness_mm) {
  if (face_thickness_mm.size() != mesh.F.rows() || !validate(mesh).empty()) return 0;
  const Eigen::VectorXd area = face_areas(mesh.V, mesh.F);
  std::vector<Eigen::Index> order;
  double total = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (face_thickness_mm(f) >= 0) {
      order.push_back(f);
      total += area(f);
    }
  if (order.empty()) return 0;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return face_thickness_mm(a) < face_thickness_mm(b);
  });
  const double quota = std::min(kRobustMinAreaShare * total, kRobustMinAreaMm2);
  double covered = 0;
  for (Eigen::Index f : order) {
    covered += area(f);
    if (covered >= quota) return face_thickness_mm(f);
  }
  return face_thickness_mm(order.back());
}

ThickenResult thicken_thin_walls(const TriMesh& mesh, const Eigen::VectorXd& required_mm,
                                 const WallThicknessOptions& options) {
  ThickenResult r;
  r.mesh = mesh;
  r.error = validate(mesh);
  if (r.error.empty() && (required_mm.size() != mesh.V.rows() || !required_mm.allFinite()))
    r.error = "wall thickness: required_mm must hold one finite value per vertex";
  if (!r.error.empty()) return r;
  std::optional<SurfaceMesh> sm = to_surface_mesh(mesh);
  if (!sm) {
    r.error = "wall thickness: the faces are not an oriented manifold surface";
    return r;
  }
  std::vector<std::vector<int>> nbrs = vertex_neighbors(mesh.F, static_cast<int>(mesh.V.rows()));
  std::vector<char> convex = convex_faces(mesh, nbrs);
  Thickening th{std::move(*sm),
                std::move(nbrs),
                face_normals(mesh.V, mesh.F),
                face_required(mesh.F, required_mm),
                std::move(convex),
                options,
                2.0 * (1.0 + kTargetMargin) * std::max(required_mm.maxCoeff(), 1e-3),
                r.warnings};
  Eigen::VectorXd t = face_sdf(th.sm, options);
  r.face_thickness_before_mm = t;
  r.min_before_mm = robust_min_thickness_mm(mesh, t);
  Eigen::VectorXd deficit = deficits(r.mesh, t, required_mm);
  for (int round = 0; round < options.max_rounds && deficit.maxCoeff() > 0; ++round) {
    if (!thicken_round(th, r.mesh, deficit, t)) break;
    deficit = deficits(r.mesh, t, required_mm);
  }
  if (deficit.maxCoeff() > 0)
    r.warnings.push_back("wall thickness: " + std::to_string((deficit.array() > 0).count()) +
                         " vertices are still thinner than required");
  r.min_after_mm = robust_min_thickness_mm(r.mesh, t);
  r.face_thickness_after_mm = t;

  Eigen::MatrixX3d N;
  Eigen::VectorXd vertex_area;
  vertex_normals_and_areas(mesh.V, mesh.F, N, vertex_area);
  const Eigen::VectorXd moved = (r.mesh.V - mesh.V).rowwise().norm();
  r.max_offset_mm = moved.maxCoeff();
  const double total = vertex_area.sum();
  r.thickened_area_share =
      total > 0 ? (moved.array() > 0).select(vertex_area, 0.0).sum() / total : 0.0;
  return r;
}

}  // namespace cs
