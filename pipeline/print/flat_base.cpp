#include "pipeline/print/flat_base.h"

#include "pipeline/core/polygon.h"
#include "pipeline/print/planar_cap.h"

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

namespace cs {
namespace {

// No vertex lies on the plane, so every crossing edge has exactly one new point.
double nudged_level(const Eigen::MatrixX3d& V, double level) {
  const double eps = 1e-7 * std::max(1.0, V.cwiseAbs().maxCoeff());
  for (int tries = 0; tries < 50; ++tries) {
    if (((V.col(2).array() - level).abs() < eps).any())
      level += 3 * eps;
    else
      break;
  }
  return level;
}

class PlaneSplitter {
 public:
  PlaneSplitter(const TexturedMesh& in, double level) : in_(in), level_(level) {
    const Eigen::Index n = in.mesh.V.rows();
    remap_.assign(static_cast<size_t>(n), -1);
    for (Eigen::Index v = 0; v < n; ++v)
      if (in.mesh.V(v, 2) > level) {
        remap_[static_cast<size_t>(v)] = static_cast<int>(V_.size());
        V_.push_back(in.mesh.V.row(v));
      }
    for (Eigen::Index t = 0; t < in.uv.rows(); ++t) uv_.push_back(in.uv.row(t));
  }

  // Adds the part of face f above the plane; records the rim edge it leaves open.
  void add_face(int f, int part, std::vector<int>& face_part) {
    int v[3], t[3], above = 0;
    for (int k = 0; k < 3; ++k) {
      v[k] = in_.mesh.F(f, k);
      t[k] = in_.face_uv(f, k);
      above += in_.mesh.V(v[k], 2) > level_;
    }
    if (above == 0) return;
    if (above == 3) {
      emit({remap(v[0]), remap(v[1]), remap(v[2])}, {t[0], t[1], t[2]}, f, part, face_part);
      return;
    }
    // Rotate so that corner 0 is the lone vertex on its side.
    const bool lone_above = above == 1;
    int r = 0;
    while ((in_.mesh.V(v[r], 2) > level_) != lone_above) ++r;
    const int a = v[r], b = v[(r + 1) % 3], c = v[(r + 2) % 3];
    const int ta = t[r], tb = t[(r + 1) % 3], tc = t[(r + 2) % 3];
    const auto [p, tp] = crossing(a, b, ta, tb);
    const auto [q, tq] = crossing(a, c, ta, tc);
    if (lone_above) {
      emit({remap(a), p, q}, {ta, tp, tq}, f, part, face_part);
      rim_next_[p] = q;
    } else {
      emit({p, remap(b), remap(c)}, {tp, tb, tc}, f, part, face_part);
      emit({p, remap(c), q}, {tp, tc, tq}, f, part, face_part);
      rim_next_[q] = p;
    }
    rim_uv_.push_back(tp);
  }

  TexturedMesh finish(std::vector<std::vector<int>>& loops, std::vector<int>& rim_uv) {
    loops = chain_loops();
    rim_uv = rim_uv_;
    TexturedMesh out;
    out.texture = in_.texture;
    out.mesh.V.resize(static_cast<Eigen::Index>(V_.size()), 3);
    for (size_t i = 0; i < V_.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = V_[i];
    out.uv.resize(static_cast<Eigen::Index>(uv_.size()), 2);
    for (size_t i = 0; i < uv_.size(); ++i) out.uv.row(static_cast<Eigen::Index>(i)) = uv_[i];
    out.mesh.F.resize(static_cast<Eigen::Index>(F_.size()), 3);
    out.face_uv.resize(static_cast<Eigen::Index>(F_.size()), 3);
    for (size_t i = 0; i < F_.size(); ++i) {
      out.mesh.F.row(static_cast<Eigen::Index>(i)) = F_[i];
      out.face_uv.row(static_cast<Eigen::Index>(i)) = FT_[i];
    }
    out.ill_textured = ill_;
    return out;
  }

 private:
  int remap(int v) const { return remap_[static_cast<size_t>(v)]; }

  void emit(Eigen::Vector3i f, Eigen::Vector3i ft, int source, int part, std::vector<int>& fp) {
    F_.push_back(f);
    FT_.push_back(ft);
    fp.push_back(part);
    const auto s = static_cast<size_t>(source);
    ill_.push_back(s < in_.ill_textured.size() ? in_.ill_textured[s] : 0);
  }

  // The new vertex and uv row where edge (u, w) crosses the plane, shared by both faces.
  std::pair<int, int> crossing(int u, int w, int tu, int tw) {
    if (u > w) std::swap(u, w), std::swap(tu, tw);
    const double zu = in_.mesh.V(u, 2), zw = in_.mesh.V(w, 2);
    const double s = (level_ - zu) / (zw - zu);
    auto [it, fresh] = vertex_of_.try_emplace({u, w}, static_cast<int>(V_.size()));
    if (fresh) {
      Eigen::RowVector3d p = (1 - s) * in_.mesh.V.row(u) + s * in_.mesh.V.row(w);
      p.z() = level_;
      V_.push_back(p);
    }
    auto [jt, uv_fresh] = uv_of_.try_emplace({u, w, tu, tw}, static_cast<int>(uv_.size()));
    if (uv_fresh) uv_.push_back((1 - s) * in_.uv.row(tu) + s * in_.uv.row(tw));
    return {it->second, jt->second};
  }

  std::vector<std::vector<int>> chain_loops() {
    std::vector<std::vector<int>> loops;
    std::unordered_map<int, bool> used;
    for (const auto& [start, next] : rim_next_) {
      if (used[start]) continue;
      std::vector<int> loop;
      int v = start;
      while (!used[v]) {
        used[v] = true;
        loop.push_back(v);
        const auto it = rim_next_.find(v);
        if (it == rim_next_.end()) break;
        v = it->second;
      }
      loops.push_back(std::move(loop));
    }
    return loops;
  }

  const TexturedMesh& in_;
  double level_;
  std::vector<int> remap_;
  std::vector<Eigen::RowVector3d> V_;
  std::vector<Eigen::RowVector2d> uv_;
  std::vector<Eigen::Vector3i> F_, FT_;
  std::vector<std::uint8_t> ill_;
  std::map<std::pair<int, int>, int> vertex_of_;
  std::map<std::tuple<int, int, int, int>, int> uv_of_;
  std::map<int, int> rim_next_;  // rim edges p -> q in the kept faces' orientation
  std::vector<int> rim_uv_;
};

// Closes the rim loops with flat caps facing down (-z).
std::string add_caps(FlatBase& base, int cap_uv) {
  const std::vector<int> ids = rim_vertices(base);
  const PlanarTriangulation cap = triangulate_nested_loops(rim_polygons(base));
  if (!cap.ok()) return "flat base: " + cap.error;
  TexturedMesh& m = base.toy;
  const Eigen::Index f0 = m.mesh.F.rows(), n = cap.F.rows();
  m.mesh.F.conservativeResize(f0 + n, 3);
  m.face_uv.conservativeResize(f0 + n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    m.mesh.F.row(f0 + i) << ids[static_cast<size_t>(cap.F(i, 0))],
        ids[static_cast<size_t>(cap.F(i, 2))], ids[static_cast<size_t>(cap.F(i, 1))];
    m.face_uv.row(f0 + i).setConstant(cap_uv);
    base.face_part.push_back(-1);
    m.ill_textured.push_back(0);
  }
  return {};
}

}  // namespace

std::vector<std::vector<Eigen::Vector2d>> rim_polygons(const FlatBase& base) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (const auto& loop : base.rim_loops) {
    out.emplace_back();
    for (int v : loop) out.back().emplace_back(base.toy.mesh.V(v, 0), base.toy.mesh.V(v, 1));
  }
  return out;
}

std::vector<int> rim_vertices(const FlatBase& base) {
  std::vector<int> out;
  for (const auto& loop : base.rim_loops) out.insert(out.end(), loop.begin(), loop.end());
  return out;
}

FlatBase cut_flat_base(const TexturedMesh& toy, const std::vector<int>& face_part, double level,
                       const FlatBaseOptions& options) {
  FlatBase base;
  if (toy.mesh.F.rows() == 0) {
    base.error = "flat base: the toy has no faces";
    return base;
  }
  base.level = nudged_level(toy.mesh.V, level);
  PlaneSplitter splitter(toy, base.level);
  for (int f = 0; f < toy.num_faces(); ++f)
    splitter.add_face(
        f, static_cast<size_t>(f) < face_part.size() ? face_part[static_cast<size_t>(f)] : -1,
        base.face_part);
  base.toy = splitter.finish(base.rim_loops, base.rim_uv);
  // Rims run counter-clockwise round material seen from above, so holes subtract.
  for (const auto& poly : rim_polygons(base)) {
    base.loop_areas.push_back(polygon::signed_area(poly));
    base.contact_area += base.loop_areas.back();
  }
  if (options.cap_uv >= 0)
    if (std::string err = add_caps(base, options.cap_uv); !err.empty()) base.error = err;
  return base;
}

}  // namespace cs
