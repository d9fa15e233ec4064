#include "pipeline/mesh/surface_distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <random>
#include <vector>

namespace cs {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

std::vector<Triangle> triangles(const TriMesh& m) {
  std::vector<Triangle> t;
  t.reserve(static_cast<size_t>(m.F.rows()));
  auto p = [&](int v) { return K::Point_3(m.V(v, 0), m.V(v, 1), m.V(v, 2)); };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    t.emplace_back(p(m.F(f, 0)), p(m.F(f, 1)), p(m.F(f, 2)));
  return t;
}

std::vector<K::Point_3> sample(const std::vector<Triangle>& tris, int count, std::mt19937& rng) {
  std::vector<double> cum(tris.size());
  double total = 0;
  for (size_t i = 0; i < tris.size(); ++i) cum[i] = total += std::sqrt(tris[i].squared_area());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<K::Point_3> out;
  out.reserve(static_cast<size_t>(count));
  for (int s = 0; s < count && total > 0; ++s) {
    const size_t i =
        static_cast<size_t>(std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin());
    const Triangle& t = tris[std::min(i, tris.size() - 1)];
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    out.push_back(t[0] + r1 * (t[1] - t[0]) + r2 * (t[2] - t[0]));
  }
  return out;
}

}  // namespace

SurfaceDistance symmetric_surface_distance(const TriMesh& a, const TriMesh& b,
                                           const SurfaceDistanceOptions& options) {
  const std::vector<Triangle> ta = triangles(a), tb = triangles(b);
  SurfaceDistance d;
  if (ta.empty() || tb.empty()) return d;
  Tree tree_a(ta.begin(), ta.end()), tree_b(tb.begin(), tb.end());
  tree_a.accelerate_distance_queries();
  tree_b.accelerate_distance_queries();
  std::mt19937 rng(options.seed);
  double sum = 0;
  long count = 0;
  for (const auto& [samples, tree] :
       {std::pair{sample(ta, options.samples_per_mesh, rng), &tree_b},
        std::pair{sample(tb, options.samples_per_mesh, rng), &tree_a}}) {
    for (const auto& p : samples) {
      const double dist = std::sqrt(tree->squared_distance(p));
      sum += dist;
      d.max = std::max(d.max, dist);
      ++count;
    }
  }
  d.mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
  return d;
}

double bounding_box_diagonal(const TriMesh& mesh) {
  if (mesh.V.rows() == 0) return 0.0;
  return (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
}

}  // namespace cs
