#include "pipeline/modeling/triangulate_outline.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <map>
#include <queue>

namespace cs {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[i];
    const auto& r = p[(i + 1) % p.size()];
    a += q.x() * r.y() - r.x() * q.y();
  }
  return 0.5 * a;
}

// Faces reachable from the infinite face without crossing a constraint are outside.
void mark_inside(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->set_in_domain(true);
  std::queue<CDT::Face_handle> queue;
  queue.push(cdt.infinite_face());
  cdt.infinite_face()->set_in_domain(false);
  while (!queue.empty()) {
    auto f = queue.front();
    queue.pop();
    for (int i = 0; i < 3; ++i) {
      if (cdt.is_constrained(CDT::Edge(f, i))) continue;
      auto n = f->neighbor(i);
      if (!n->is_in_domain()) continue;
      n->set_in_domain(false);
      queue.push(n);
    }
  }
}

bool on_boundary(const CDT& cdt, CDT::Vertex_handle v) {
  auto e = cdt.incident_edges(v), end = e;
  if (e == nullptr) return false;
  do {
    if (cdt.is_constrained(*e)) return true;
  } while (++e != end);
  return false;
}

// An interior edge joining two boundary vertices would be shared by four faces once the two
// sides are joined along the outline; splitting it keeps the doubled mesh manifold.
int split_chords(CDT& cdt) {
  std::vector<K::Point_2> midpoints;
  for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
    if (cdt.is_constrained(*e)) continue;
    auto f = e->first;
    if (!f->is_in_domain()) continue;
    auto a = f->vertex(CDT::cw(e->second)), b = f->vertex(CDT::ccw(e->second));
    if (on_boundary(cdt, a) && on_boundary(cdt, b))
      midpoints.push_back(CGAL::midpoint(a->point(), b->point()));
  }
  for (const auto& p : midpoints) cdt.insert(p);
  if (!midpoints.empty()) mark_inside(cdt);
  return static_cast<int>(midpoints.size());
}

}  // namespace

std::vector<Eigen::Vector2d> resample_closed_polygon(const std::vector<Eigen::Vector2d>& polygon,
                                                     double spacing) {
  const size_t n = polygon.size();
  std::vector<double> cum(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) cum[i + 1] = cum[i] + (polygon[(i + 1) % n] - polygon[i]).norm();
  const double perimeter = cum[n];
  const int count = std::max(3, static_cast<int>(std::lround(perimeter / spacing)));
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(count));
  size_t seg = 0;
  for (int k = 0; k < count; ++k) {
    const double s = perimeter * k / count;
    while (seg + 1 < n && cum[seg + 1] < s) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double t = len > 0 ? (s - cum[seg]) / len : 0.0;
    out.push_back(polygon[seg] + t * (polygon[(seg + 1) % n] - polygon[seg]));
  }
  return out;
}

OutlineTriangulation triangulate_outline(const std::vector<Eigen::Vector2d>& outline_in,
                                         const TriangulateOutlineOptions& options) {
  OutlineTriangulation out;
  if (outline_in.size() < 3) {
    out.error = "outline has fewer than 3 points";
    return out;
  }
  std::vector<Eigen::Vector2d> outline = outline_in;
  double area = signed_area(outline);
  if (area < 0) {
    std::reverse(outline.begin(), outline.end());
    area = -area;
  }
  if (!(area > 0)) {
    out.error = "outline encloses no area";
    return out;
  }
  // Edge length of an equilateral triangle such that target_triangles of them cover the area.
  const double h =
      std::sqrt(4.0 * area / (std::sqrt(3.0) * std::max(16, options.target_triangles)));
  out.target_edge_length = h;
  const std::vector<Eigen::Vector2d> ring = resample_closed_polygon(outline, h);

  try {
    CDT cdt;
    std::vector<CDT::Vertex_handle> handles;
    handles.reserve(ring.size());
    for (const auto& p : ring) handles.push_back(cdt.insert(K::Point_2(p.x(), p.y())));
    for (size_t i = 0; i < handles.size(); ++i) {
      auto a = handles[i], b = handles[(i + 1) % handles.size()];
      if (a != b) cdt.insert_constraint(a, b);
    }
    const double rad = options.min_angle_deg * M_PI / 180.0;
    const double shape_bound = std::sin(rad) * std::sin(rad);
    // The mesher refines below its edge bound; 1.5 h lands close to the requested count.
    CGAL::refine_Delaunay_mesh_2(cdt, Criteria(shape_bound, 1.5 * h));
    mark_inside(cdt);
    for (int round = 0; round < 8 && split_chords(cdt) > 0; ++round) {
    }

    int next = 0;
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
    std::vector<Eigen::Vector2d> verts;
    std::vector<Eigen::Vector3i> faces;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (!f->is_in_domain()) continue;
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        auto v = f->vertex(k);
        if (v->info() < 0) {
          v->info() = next++;
          verts.emplace_back(v->point().x(), v->point().y());
        }
        tri[k] = v->info();
      }
      faces.push_back(tri);  // CGAL faces are counter-clockwise
    }
    // Boundary loop: constrained edges with the domain on their left.
    std::map<int, int> successor;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (!f->is_in_domain()) continue;
      for (int i = 0; i < 3; ++i) {
        if (!cdt.is_constrained(CDT::Edge(f, i))) continue;
        const int a = f->vertex(CDT::ccw(i))->info(), b = f->vertex(CDT::cw(i))->info();
        successor[a] = b;
      }
    }
    if (successor.empty()) {
      out.error = "outline produced no interior triangles";
      return out;
    }
    const int start = successor.begin()->first;
    int cur = start;
    do {
      out.boundary.push_back(cur);
      auto it = successor.find(cur);
      if (it == successor.end() || out.boundary.size() > successor.size()) {
        out.error = "outline boundary is not a single loop (the outline may touch itself)";
        return out;
      }
      cur = it->second;
    } while (cur != start);
    if (out.boundary.size() != successor.size()) {
      out.error = "outline region is not a single piece";
      return out;
    }
    out.V.resize(static_cast<Eigen::Index>(verts.size()), 2);
    for (size_t i = 0; i < verts.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = verts[i];
    out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = faces[i];
  } catch (const std::exception& e) {
    out = OutlineTriangulation{};
    out.error = std::string("outline could not be triangulated: ") + e.what();
  }
  return out;
}

}  // namespace cs
