// Boolean union of the parts on CGAL Polygon Mesh Processing (see union_parts.h). This is the
// assembly's only CGAL-heavy translation unit: corefinement, AABB closest points, remeshing and
// smoothing live here together so that the build pays for their templates once.
#include "pipeline/assembly/union_parts.h"

#include "pipeline/mesh/mesh_checks.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Cartesian_converter.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/smooth_shape.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <chrono>
#include <limits>
#include <map>
#include <queue>

namespace cs {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
namespace params = PMP::parameters;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using EdgeIndex = Mesh::Edge_index;
using ExactPointMap = Mesh::Property_map<VertexIndex, EK::Point_3>;
using ExactComputedMap = Mesh::Property_map<VertexIndex, bool>;
using FaceIntMap = Mesh::Property_map<FaceIndex, int>;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The vertex point map of CGAL's consecutive-booleans example: corefinement reads and writes
// exact points, the mesh keeps their rounded copies, so a later union starts from the exact
// intersection points of the earlier ones rather than from their rounding.
struct CorefPointMap {
  using value_type = EK::Point_3;
  using reference = const EK::Point_3&;
  using key_type = VertexIndex;
  using category = boost::read_write_property_map_tag;

  ExactPointMap* exact = nullptr;
  ExactComputedMap* computed = nullptr;
  Mesh* mesh = nullptr;

  friend reference get(const CorefPointMap& map, key_type v) {
    if (!(*map.computed)[v]) {
      (*map.exact)[v] = CGAL::Cartesian_converter<K, EK>()(map.mesh->point(v));
      (*map.computed)[v] = true;
    }
    return (*map.exact)[v];
  }
  friend void put(const CorefPointMap& map, key_type v, const EK::Point_3& p) {
    (*map.computed)[v] = true;
    (*map.exact)[v] = p;
    map.mesh->point(v) = CGAL::Cartesian_converter<EK, K>()(p);
  }
};

struct ExactMesh {
  Mesh mesh;
  ExactPointMap exact;
  ExactComputedMap computed;
  FaceIntMap part, face;

  void attach() {
    exact = mesh.add_property_map<VertexIndex, EK::Point_3>("v:exact").first;
    computed = mesh.add_property_map<VertexIndex, bool>("v:exact_computed", false).first;
    part = mesh.add_property_map<FaceIndex, int>("f:part", -1).first;
    face = mesh.add_property_map<FaceIndex, int>("f:face", -1).first;
  }
  CorefPointMap point_map() { return CorefPointMap{&exact, &computed, &mesh}; }
};

// Carries each face's origin (part, face of that part) through corefinement.
struct OriginVisitor : public PMP::Corefinement::Default_visitor<Mesh> {
  std::map<const Mesh*, std::pair<FaceIntMap, FaceIntMap>>* maps = nullptr;
  std::pair<int, int> current{-1, -1};

  void before_subface_creations(FaceIndex f_old, Mesh& tm) {
    auto& m = maps->at(&tm);
    current = {m.first[f_old], m.second[f_old]};
  }
  void after_subface_created(FaceIndex f_new, Mesh& tm) {
    auto& m = maps->at(&tm);
    m.first[f_new] = current.first;
    m.second[f_new] = current.second;
  }
  void after_face_copy(FaceIndex f_src, const Mesh& tm_src, FaceIndex f_tgt, Mesh& tm_tgt) {
    auto& s = maps->at(&tm_src);
    auto& t = maps->at(&tm_tgt);
    t.first[f_tgt] = s.first[f_src];
    t.second[f_tgt] = s.second[f_src];
  }
};

bool to_surface_mesh(const TriMesh& in, Mesh& out) {
  std::vector<VertexIndex> vi;
  vi.reserve(static_cast<size_t>(in.V.rows()));
  for (Eigen::Index v = 0; v < in.V.rows(); ++v)
    vi.push_back(out.add_vertex(K::Point_3(in.V(v, 0), in.V(v, 1), in.V(v, 2))));
  for (Eigen::Index f = 0; f < in.F.rows(); ++f) {
    const FaceIndex face =
        out.add_face(vi[static_cast<size_t>(in.F(f, 0))], vi[static_cast<size_t>(in.F(f, 1))],
                     vi[static_cast<size_t>(in.F(f, 2))]);
    if (face == Mesh::null_face()) return false;
  }
  return true;
}

int count_components(const Mesh& mesh) {
  auto fcc = std::vector<std::size_t>(mesh.number_of_faces());
  std::map<FaceIndex, std::size_t> index;
  std::size_t i = 0;
  for (FaceIndex f : mesh.faces()) index[f] = i++;
  auto map = boost::make_assoc_property_map(index);
  std::map<FaceIndex, std::size_t> comp;
  auto cmap = boost::make_assoc_property_map(comp);
  return static_cast<int>(PMP::connected_components(mesh, cmap, params::face_index_map(map)));
}

// Compacts the mesh and copies it out; `vertex_of` / `face_of` give the new index of each
// element of the compacted mesh, in order.
TriMesh to_tri_mesh(Mesh& mesh) {
  mesh.collect_garbage();
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(mesh.number_of_vertices()), 3);
  for (VertexIndex v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  out.F.resize(static_cast<Eigen::Index>(mesh.number_of_faces()), 3);
  for (FaceIndex f : mesh.faces()) {
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      out.F(static_cast<Eigen::Index>(f.idx()), k++) = static_cast<int>(v.idx());
  }
  return out;
}

// Vertices within `radius` (along edges) of a vertex on a marked edge.
std::vector<char> band_vertices(const Mesh& mesh, const Mesh::Property_map<EdgeIndex, bool>& marked,
                                double radius) {
  std::vector<double> dist(mesh.number_of_vertices() + mesh.number_of_removed_vertices(),
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, VertexIndex>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (EdgeIndex e : mesh.edges()) {
    if (!marked[e]) continue;
    for (int k = 0; k < 2; ++k) {
      const VertexIndex v = mesh.vertex(e, static_cast<unsigned>(k));
      if (dist[v.idx()] > 0) {
        dist[v.idx()] = 0;
        queue.push({0.0, v});
      }
    }
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v.idx()]) continue;
    for (auto h : CGAL::halfedges_around_target(mesh.halfedge(v), mesh)) {
      const VertexIndex u = mesh.source(h);
      const double nd = d + std::sqrt(CGAL::squared_distance(mesh.point(u), mesh.point(v)));
      if (nd <= radius && nd < dist[u.idx()]) {
        dist[u.idx()] = nd;
        queue.push({nd, u});
      }
    }
  }
  std::vector<char> in(dist.size(), 0);
  for (std::size_t i = 0; i < dist.size(); ++i) in[i] = std::isfinite(dist[i]) ? 1 : 0;
  return in;
}

using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct PartTree {
  Triangles triangles;
  std::unique_ptr<Tree> tree;
};

// Barycentric weights of point p (on or near the plane of face f of `mesh`).
Eigen::Vector3d barycentric(const TriMesh& mesh, int f, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                        c = mesh.V.row(mesh.F(f, 2));
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double area2 = n.squaredNorm();
  Eigen::Vector3d w(1.0 / 3, 1.0 / 3, 1.0 / 3);
  if (area2 > 0) {
    w[0] = (b - p).cross(c - p).dot(n) / area2;
    w[1] = (c - p).cross(a - p).dot(n) / area2;
    w[2] = 1.0 - w[0] - w[1];
  }
  return w;
}

// Whether x lies on face f (within tolerance of its plane, inside its edges).
bool lies_in_face(const TriMesh& mesh, int f, const Eigen::Vector3d& x, double tolerance) {
  const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                        c = mesh.V.row(mesh.F(f, 2));
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double length = n.norm();
  if (!(length > 0)) return false;
  if (std::abs((x - a).dot(n)) / length > tolerance) return false;
  const Eigen::Vector3d w = barycentric(mesh, f, x);
  return w.minCoeff() > -1e-6;
}

// The coordinates of corner k of face f: per-vertex or per-corner values.
Eigen::Vector2d corner_value(const TriMesh& mesh, const Eigen::MatrixX2d& values, int f, int k) {
  const bool per_corner = values.rows() == 3 * mesh.F.rows() && values.rows() != mesh.V.rows();
  return per_corner ? values.row(3 * f + k).transpose() : values.row(mesh.F(f, k)).transpose();
}

Eigen::Vector2d interpolate(const TriMesh& mesh, const Eigen::MatrixX2d& values, int f,
                            const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = barycentric(mesh, f, p);
  return w[0] * corner_value(mesh, values, f, 0) + w[1] * corner_value(mesh, values, f, 1) +
         w[2] * corner_value(mesh, values, f, 2);
}

// Harmonic map of `coords` over the free vertices, the others fixed; cotangent weights clamped
// to be positive so that the solution stays inside the convex hull of its boundary values.
void harmonic_stitch(const TriMesh& mesh, const std::vector<std::uint8_t>& free_vertex,
                     Eigen::MatrixX2d& coords) {
  const int nv = static_cast<int>(mesh.V.rows());
  std::vector<int> index(static_cast<size_t>(nv), -1);
  int nf = 0;
  for (int v = 0; v < nv; ++v)
    if (free_vertex[static_cast<size_t>(v)]) index[static_cast<size_t>(v)] = nf++;
  if (nf == 0) return;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(nf, 2);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(nf);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k), j = mesh.F(f, (k + 1) % 3), o = mesh.F(f, (k + 2) % 3);
      const Eigen::Vector3d u = mesh.V.row(i) - mesh.V.row(o), w = mesh.V.row(j) - mesh.V.row(o);
      const double cross = u.cross(w).norm();
      const double cot = cross > 1e-12 ? u.dot(w) / cross : 0.0;
      const double weight = std::max(0.5 * cot, 1e-6);
      for (const auto& [a, b] : {std::pair{i, j}, std::pair{j, i}}) {
        const int ra = index[static_cast<size_t>(a)];
        if (ra < 0) continue;
        diagonal[ra] += weight;
        const int rb = index[static_cast<size_t>(b)];
        if (rb >= 0)
          triplets.emplace_back(ra, rb, -weight);
        else
          rhs.row(ra) += weight * coords.row(b);
      }
    }
  }
  for (int r = 0; r < nf; ++r) triplets.emplace_back(r, r, diagonal[r]);
  Eigen::SparseMatrix<double> L(nf, nf);
  L.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success) return;
  const Eigen::MatrixX2d x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return;
  for (int v = 0; v < nv; ++v)
    if (index[static_cast<size_t>(v)] >= 0) coords.row(v) = x.row(index[static_cast<size_t>(v)]);
}

using OriginMaps = std::map<const Mesh*, std::pair<FaceIntMap, FaceIntMap>>;
using EdgeBoolMap = Mesh::Property_map<EdgeIndex, bool>;

// Converts every part to a CGAL mesh whose faces remember their origin (part, face of that
// part). False, with `out.error` set, at the first part that cannot be converted.
bool import_parts(const std::vector<PartSurface>& parts, std::vector<ExactMesh>& meshes,
                  OriginMaps& origin_maps, UnionResult& out) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Eigen::Index rows = parts[i].coords.rows();
    if (rows != parts[i].mesh.V.rows() && rows != 3 * parts[i].mesh.F.rows()) {
      out.error = "part \"" + parts[i].name + "\": texture coordinates do not match its mesh";
      out.parts_involved = {parts[i].name};
      return false;
    }
    if (!to_surface_mesh(parts[i].mesh, meshes[i].mesh)) {
      out.error = "part \"" + parts[i].name + "\" is not a valid closed surface";
      out.parts_involved = {parts[i].name};
      return false;
    }
    meshes[i].attach();
    int f = 0;
    for (FaceIndex face : meshes[i].mesh.faces()) {
      meshes[i].part[face] = static_cast<int>(i);
      meshes[i].face[face] = f++;
    }
    origin_maps[&meshes[i].mesh] = {meshes[i].part, meshes[i].face};
  }
  return true;
}

// Unions parts 1, 2, ... into meshes[0] in part order; `marked` (on meshes[0]) collects the
// edges of the intersection curves. False, with `out.error` set, at the first part that fails.
bool union_in_order(const std::vector<PartSurface>& parts, std::vector<ExactMesh>& meshes,
                    OriginMaps& origin_maps, EdgeBoolMap& marked, UnionResult& out) {
  ExactMesh& result = meshes[0];
  for (std::size_t i = 1; i < parts.size(); ++i) {
    OriginVisitor visitor;
    visitor.maps = &origin_maps;
    bool ok = false;
    try {
      ok = PMP::corefine_and_compute_union(
          result.mesh, meshes[i].mesh, result.mesh,
          params::vertex_point_map(result.point_map()).visitor(visitor),
          params::vertex_point_map(meshes[i].point_map()),
          params::vertex_point_map(result.point_map()).edge_is_constrained_map(marked));
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) {
      out.error = "the union of part \"" + parts[i].name +
                  "\" with the parts before it is not a valid solid (the surfaces meet in a "
                  "way the union cannot join, e.g. along a shared face or a single point)";
      out.parts_involved = {parts[i].name};
      return false;
    }
    if (count_components(result.mesh) > 1) {
      out.error = "part \"" + parts[i].name +
                  "\" does not touch the parts before it: it would print as a separate piece; "
                  "move it (depth) so that it overlaps its parent";
      out.parts_involved = {parts[i].name};
      out.separate_piece = true;
      return false;
    }
  }
  return true;
}

double mean_edge_length(const Mesh& mesh) {
  double edge_sum = 0;
  for (EdgeIndex e : mesh.edges())
    edge_sum += std::sqrt(
        CGAL::squared_distance(mesh.point(mesh.vertex(e, 0)), mesh.point(mesh.vertex(e, 1))));
  return edge_sum / std::max<std::size_t>(1, mesh.number_of_edges());
}

// The faces with at least one vertex in `band`, into band_faces (cleared first).
void collect_band_faces(const Mesh& mesh, const std::vector<char>& band,
                        std::vector<FaceIndex>& band_faces) {
  band_faces.clear();
  for (FaceIndex f : mesh.faces()) {
    bool any = false;
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      any = any || band[v.idx()];
    if (any) band_faces.push_back(f);
  }
}

// Isotropic remeshing, then mean-curvature smoothing, of the band within `radius` of the marked
// edges, in place. Throws what CGAL throws.
void remesh_and_smooth_band(ExactMesh& result, EdgeBoolMap& marked, double mean_edge, double radius,
                            const UnionPartsOptions& options) {
  Mesh& mesh = result.mesh;
  std::vector<char> band = band_vertices(mesh, marked, radius);
  std::vector<FaceIndex> band_faces;
  collect_band_faces(mesh, band, band_faces);
  if (options.remesh_iterations > 0 && !band_faces.empty()) {
    // Remeshing recycles the slots of the faces it removes, so the band's origins are
    // forgotten first: its new faces are placed by closest point below.
    for (FaceIndex f : band_faces) {
      result.part[f] = -1;
      result.face[f] = -1;
    }
    PMP::isotropic_remeshing(
        band_faces, mean_edge, mesh,
        params::number_of_iterations(static_cast<unsigned>(options.remesh_iterations))
            .edge_is_constrained_map(marked)
            .protect_constraints(false));
    mesh.collect_garbage();
    band = band_vertices(mesh, marked, radius);
    collect_band_faces(mesh, band, band_faces);
  }
  if (options.smoothing_iterations > 0 && !band_faces.empty()) {
    auto fixed = mesh.add_property_map<VertexIndex, bool>("v:fixed", false).first;
    for (VertexIndex v : mesh.vertices()) fixed[v] = !band[v.idx()];
    PMP::smooth_shape(
        band_faces, mesh, options.smoothing_time * mean_edge * mean_edge,
        params::number_of_iterations(static_cast<unsigned>(options.smoothing_iterations))
            .vertex_is_constrained_map(fixed));
    mesh.remove_property_map(fixed);
  }
}

// Smooths the junction bands of the union (when there are junctions and smoothing is asked
// for) and sets out.mesh and out.smoothed; the union is put back to `unsmoothed` (its copy)
// wherever smoothing fails or leaves a self-intersecting, open or non-manifold mesh.
void smooth_junctions(ExactMesh& result, const Mesh& unsmoothed, EdgeBoolMap& marked,
                      bool has_junction, double mean_edge, double radius,
                      const UnionPartsOptions& options, UnionResult& out) {
  Mesh& mesh = result.mesh;
  if (has_junction && (options.remesh_iterations > 0 || options.smoothing_iterations > 0)) {
    try {
      remesh_and_smooth_band(result, marked, mean_edge, radius, options);
      out.smoothed = true;
    } catch (const std::exception&) {
      mesh = unsmoothed;
      out.smoothed = false;
    }
  }
  out.mesh = to_tri_mesh(mesh);
  if (out.smoothed) {
    const MeshChecks checks = check_mesh(out.mesh);
    if (checks.self_intersections > 0 || !checks.closed || !checks.manifold) {
      mesh = unsmoothed;
      out.mesh = to_tri_mesh(mesh);
      out.smoothed = false;
    }
  }
}

// One AABB tree per part, over the part's own faces.
std::vector<PartTree> build_part_trees(const std::vector<PartSurface>& parts) {
  std::vector<PartTree> trees(parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const TriMesh& m = parts[i].mesh;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      auto p = [&](int k) {
        return K::Point_3(m.V(m.F(f, k), 0), m.V(m.F(f, k), 1), m.V(m.F(f, k), 2));
      };
      trees[i].triangles.emplace_back(p(0), p(1), p(2));
    }
    trees[i].tree = std::make_unique<Tree>(trees[i].triangles.begin(), trees[i].triangles.end());
    trees[i].tree->accelerate_distance_queries();
  }
  return trees;
}

// Closest point of q on part `only` (or on every part when only < 0): (part, face, point).
std::tuple<int, int, Eigen::Vector3d> closest_on_parts(const std::vector<PartTree>& trees,
                                                       const Eigen::Vector3d& q, int only) {
  const K::Point_3 query(q.x(), q.y(), q.z());
  double best = std::numeric_limits<double>::infinity();
  std::tuple<int, int, Eigen::Vector3d> hit{0, 0, q};
  for (int i = 0; i < static_cast<int>(trees.size()); ++i) {
    if (only >= 0 && i != only) continue;
    const auto [point, primitive] =
        trees[static_cast<size_t>(i)].tree->closest_point_and_primitive(query);
    const double d = CGAL::squared_distance(point, query);
    if (d < best) {
      best = d;
      hit = {i, static_cast<int>(primitive - trees[static_cast<size_t>(i)].triangles.begin()),
             Eigen::Vector3d(point.x(), point.y(), point.z())};
    }
  }
  return hit;
}

// Per-corner coordinates, face parts and ill-textured flags of out.mesh (the compacted `mesh`;
// out's arrays sized), each face from the part face it came from (or, when remeshing forgot
// that, the closest one). remeshed_vertex_coords / _done (#V x 2, #V zeros): the coordinates of
// vertices placed by closest point, computed once each.
void corner_coords_from_parts(const std::vector<PartSurface>& parts, const Mesh& mesh,
                              FaceIntMap& face_part, FaceIntMap& face_face,
                              const std::vector<PartTree>& trees, double mean_edge,
                              Eigen::MatrixX2d& remeshed_vertex_coords,
                              std::vector<char>& remeshed_vertex_done, UnionResult& out) {
  for (FaceIndex f : mesh.faces()) {
    const int fi = static_cast<int>(f.idx());
    int part = face_part[f], face = face_face[f];
    const bool known = part >= 0 && face >= 0;
    if (!known) {
      const Eigen::Vector3d c =
          (out.mesh.V.row(out.mesh.F(fi, 0)) + out.mesh.V.row(out.mesh.F(fi, 1)) +
           out.mesh.V.row(out.mesh.F(fi, 2))) /
          3.0;
      const auto hit = closest_on_parts(trees, c, -1);
      part = std::get<0>(hit);
      face = std::get<1>(hit);
    }
    out.face_part[static_cast<size_t>(fi)] = part;
    const PartSurface& source = parts[static_cast<size_t>(part)];
    out.ill_textured[static_cast<size_t>(fi)] =
        source.ill_textured.empty() ? 0 : source.ill_textured[static_cast<size_t>(face)];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d x = out.mesh.V.row(out.mesh.F(fi, k));
      if (known && lies_in_face(source.mesh, face, x, 1e-7 * mean_edge)) {
        // Corefinement cuts faces without moving them: the corner lies in its source face.
        out.corner_coords.row(3 * fi + k) = interpolate(source.mesh, source.coords, face, x);
      } else {
        // A remeshed face: each corner from its vertex's closest point on the parts, the same
        // for every face around that vertex.
        const int v = out.mesh.F(fi, k);
        if (!remeshed_vertex_done[static_cast<size_t>(v)]) {
          const auto [p2, f2, point] = closest_on_parts(trees, x, -1);
          remeshed_vertex_coords.row(v) =
              interpolate(parts[static_cast<size_t>(p2)].mesh,
                          parts[static_cast<size_t>(p2)].coords, f2, point);
          remeshed_vertex_done[static_cast<size_t>(v)] = 1;
        }
        out.corner_coords.row(3 * fi + k) = remeshed_vertex_coords.row(v);
      }
    }
  }
}

// Stitch across the junctions: marks out.junction (the band within `radius` of the marked
// edges) and replaces the corner coordinates there by a harmonic map from the corner values
// around it (their mean where a vertex's corners disagree, on a texture seam of a part).
void stitch_junctions(const Mesh& mesh, const EdgeBoolMap& marked, double radius,
                      UnionResult& out) {
  const Eigen::Index nv = out.mesh.V.rows(), nf = out.mesh.F.rows();
  const std::vector<char> band = band_vertices(mesh, marked, radius);
  for (VertexIndex v : mesh.vertices()) out.junction[v.idx()] = band[v.idx()] ? 1 : 0;
  Eigen::MatrixX2d vertex_coords = Eigen::MatrixX2d::Zero(nv, 2);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(nv);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      vertex_coords.row(out.mesh.F(f, k)) += out.corner_coords.row(3 * f + k);
      count[out.mesh.F(f, k)] += 1;
    }
  for (Eigen::Index v = 0; v < nv; ++v)
    if (count[v] > 0) vertex_coords.row(v) /= count[v];
  harmonic_stitch(out.mesh, out.junction, vertex_coords);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (out.junction[static_cast<size_t>(out.mesh.F(f, k))])
        out.corner_coords.row(3 * f + k) = vertex_coords.row(out.mesh.F(f, k));
}

}  // namespace

bool solids_intersect(const TriMesh& a, const TriMesh& b) {
  Mesh ma, mb;
  if (!to_surface_mesh(a, ma) || !to_surface_mesh(b, mb)) return false;
  try {
    return PMP::do_intersect(ma, mb, params::do_overlap_test_of_bounded_sides(true),
                             params::do_overlap_test_of_bounded_sides(true));
  } catch (...) {
    return false;
  }
}

UnionResult union_parts(const std::vector<PartSurface>& parts, const UnionPartsOptions& options) {
  UnionResult out;
  if (parts.empty()) {
    out.error = "no parts to join";
    return out;
  }
  const auto t_union = std::chrono::steady_clock::now();
  std::vector<ExactMesh> meshes(parts.size());
  OriginMaps origin_maps;
  if (!import_parts(parts, meshes, origin_maps, out)) return out;
  ExactMesh& result = meshes[0];
  EdgeBoolMap marked = result.mesh.add_property_map<EdgeIndex, bool>("e:junction", false).first;
  if (!union_in_order(parts, meshes, origin_maps, marked, out)) return out;
  out.union_ms = ms_since(t_union);

  // Junction band, remeshing and smoothing.
  const auto t_smooth = std::chrono::steady_clock::now();
  Mesh& mesh = result.mesh;
  const double mean_edge = mean_edge_length(mesh);
  const double radius = options.band_radius_edges * mean_edge;
  const bool has_junction = parts.size() > 1;
  // The working copies are owned here, with the lifetimes they had when this was one function:
  // the allocation sequence stays as it was (corefinement orders its boxes by address, so a
  // later union depends on the heap's layout).
  Mesh unsmoothed = mesh;
  smooth_junctions(result, unsmoothed, marked, has_junction, mean_edge, radius, options, out);
  out.smooth_ms = ms_since(t_smooth);

  // Texture coordinates: closest point on the part each vertex's faces came from.
  const auto t_coords = std::chrono::steady_clock::now();
  // Handles fetched again: restoring the unsmoothed copy replaced the property arrays.
  FaceIntMap face_part = mesh.property_map<FaceIndex, int>("f:part").first;
  FaceIntMap face_face = mesh.property_map<FaceIndex, int>("f:face").first;
  marked = mesh.property_map<EdgeIndex, bool>("e:junction").first;
  const std::vector<PartTree> trees = build_part_trees(parts);
  const Eigen::Index nv = out.mesh.V.rows(), nf = out.mesh.F.rows();
  out.face_part.assign(static_cast<size_t>(nf), -1);
  out.ill_textured.assign(static_cast<size_t>(nf), 0);
  out.corner_coords.resize(3 * nf, 2);
  Eigen::MatrixX2d remeshed_vertex_coords(nv, 2);
  std::vector<char> remeshed_vertex_done(static_cast<size_t>(nv), 0);
  corner_coords_from_parts(parts, mesh, face_part, face_face, trees, mean_edge,
                           remeshed_vertex_coords, remeshed_vertex_done, out);
  out.junction.assign(static_cast<size_t>(nv), 0);
  if (has_junction) stitch_junctions(mesh, marked, radius, out);
  out.coords_ms = ms_since(t_coords);
  return out;
}

}  // namespace cs
