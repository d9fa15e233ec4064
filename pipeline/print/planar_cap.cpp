#include "pipeline/print/planar_cap.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <deque>

namespace cs {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceNesting {
  int level = -1;  // constrained edges crossed from the infinite face
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceNesting, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Flood-fills the faces reachable from `start` without crossing a constraint with `level`;
// constrained edges met on the way go to `border`.
void flood(CDT& cdt, CDT::Face_handle start, int level, std::deque<CDT::Edge>& border) {
  std::deque<CDT::Face_handle> queue{start};
  while (!queue.empty()) {
    CDT::Face_handle f = queue.front();
    queue.pop_front();
    if (f->info().level != -1) continue;
    f->info().level = level;
    for (int i = 0; i < 3; ++i) {
      CDT::Face_handle n = f->neighbor(i);
      if (n->info().level != -1) continue;
      if (cdt.is_constrained(CDT::Edge(f, i)))
        border.emplace_back(f, i);
      else
        queue.push_back(n);
    }
  }
}

void mark_nesting(CDT& cdt) {
  std::deque<CDT::Edge> border;
  flood(cdt, cdt.infinite_face(), 0, border);
  while (!border.empty()) {
    const CDT::Edge e = border.front();
    border.pop_front();
    CDT::Face_handle n = e.first->neighbor(e.second);
    if (n->info().level == -1) flood(cdt, n, e.first->info().level + 1, border);
  }
}

}  // namespace

PlanarTriangulation triangulate_nested_loops(
    const std::vector<std::vector<Eigen::Vector2d>>& loops) {
  PlanarTriangulation out;
  CDT cdt;
  int index = 0;
  for (const auto& loop : loops) {
    if (loop.size() < 3) {
      out.error = "a cap loop has fewer than three points";
      return out;
    }
    std::vector<CDT::Vertex_handle> handles;
    for (const auto& p : loop) {
      handles.push_back(cdt.insert(K::Point_2(p.x(), p.y())));
      handles.back()->info() = index++;
    }
    for (size_t i = 0; i < handles.size(); ++i)
      cdt.insert_constraint(handles[i], handles[(i + 1) % handles.size()]);
  }
  // A shared point merges two vertices; a crossing adds one: either breaks the cap's edges.
  if (static_cast<int>(cdt.number_of_vertices()) != index) {
    out.error = "cap loops cross or share points";
    return out;
  }
  mark_nesting(cdt);
  std::vector<Eigen::Vector3i> faces;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().level % 2 == 1)
      faces.emplace_back(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info());
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = faces[i];
  return out;
}

}  // namespace cs
