#include "pipeline/assembly/twin_texture_transfer.h"

#include "pipeline/build_creature.h"
#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace cs {
namespace {

std::int64_t edge_key(int a, int b) {
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

std::vector<Eigen::Vector2d> seam_polyline(const TriMesh& mesh, const std::vector<int>& seam) {
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(seam.size());
  for (int v : seam) poly.emplace_back(mesh.V(v, 0), mesh.V(v, 1));
  return poly;
}

// Arc-length fraction of each seam vertex from the junction point (samples.start_arc), in [0, 1).
std::vector<double> seam_fractions(const std::vector<Eigen::Vector2d>& poly,
                                   const OutlineSamples& samples) {
  std::vector<double> t(poly.size(), 0.0);
  double arc = 0;
  for (size_t k = 0; k < poly.size(); ++k) {
    if (k > 0) arc += (poly[k] - poly[k - 1]).norm();
    const double from_start =
        std::fmod(arc - samples.start_arc + samples.perimeter, samples.perimeter);
    t[k] = std::clamp(from_start / samples.perimeter, 0.0, std::nextafter(1.0, 0.0));
  }
  return t;
}

// The seam loop from the junction (increasing t), as a disc boundary for half h with its angles.
void half_boundary(const std::vector<int>& seam, const std::vector<double>& seam_t,
                   const std::vector<double>& target_t, int half, std::vector<int>& boundary,
                   std::vector<double>& angles) {
  std::vector<size_t> order(seam.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return seam_t[a] < seam_t[b]; });
  if (half == 1) std::reverse(order.begin(), order.end());
  boundary.clear();
  angles.clear();
  for (size_t k : order) {
    boundary.push_back(seam[k]);
    angles.push_back((half == 0 ? 2 * M_PI : -2 * M_PI) * target_t[k]);
  }
}

// Uniform-grid point location in a planar triangulation (the near twin's disc).
class DiscLocator {
 public:
  DiscLocator(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F) : uv_(uv), F_(F) {
    cells_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(F.rows()) / 2.0)));
    grid_.assign(static_cast<size_t>(cells_ * cells_), {});
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      Eigen::Vector2d lo = uv.row(F(f, 0)), hi = lo;
      for (int c = 1; c < 3; ++c) {
        lo = lo.cwiseMin(uv.row(F(f, c)).transpose());
        hi = hi.cwiseMax(uv.row(F(f, c)).transpose());
      }
      const auto [x0, y0] = cell(lo);
      const auto [x1, y1] = cell(hi);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          grid_[static_cast<size_t>(y * cells_ + x)].push_back(static_cast<int>(f));
    }
  }

  // Face and barycentric coordinates of p; outside the triangulation, of the nearest face with
  // its coordinates clamped onto it (`inside` false).
  int locate(const Eigen::Vector2d& p, Eigen::Vector3d& bary, bool& inside) const {
    const auto [cx, cy] = cell(p);
    int best_face = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    auto test = [&](int f) {
      const Eigen::Vector3d b = barycentric(f, p);
      const double score = b.minCoeff();
      if (score > best_score) {
        best_score = score;
        best_face = f;
        bary = b;
      }
    };
    for (int ring = 0; ring <= 1 && best_score < -1e-12; ++ring)
      for (int y = std::max(0, cy - ring); y <= std::min(cells_ - 1, cy + ring); ++y)
        for (int x = std::max(0, cx - ring); x <= std::min(cells_ - 1, cx + ring); ++x)
          for (int f : grid_[static_cast<size_t>(y * cells_ + x)]) test(f);
    if (best_score < -1e-12) {
      // Nearest face by distance to its clamped point (the sliver between chord and circle).
      double best_dist = std::numeric_limits<double>::infinity();
      for (int f = 0; f < F_.rows(); ++f) {
        const Eigen::Vector3d b = clamp(barycentric(f, p));
        const Eigen::Vector2d q =
            b(0) * uv_.row(F_(f, 0)) + b(1) * uv_.row(F_(f, 1)) + b(2) * uv_.row(F_(f, 2));
        const double d = (q - p).squaredNorm();
        if (d < best_dist) {
          best_dist = d;
          best_face = f;
          bary = b;
        }
      }
      inside = false;
      return best_face;
    }
    inside = true;
    bary = clamp(bary);
    return best_face;
  }

 private:
  std::pair<int, int> cell(const Eigen::Vector2d& p) const {
    auto c = [&](double x) {
      return std::clamp(static_cast<int>(std::floor((x + 1.0) * 0.5 * cells_)), 0, cells_ - 1);
    };
    return {c(p.x()), c(p.y())};
  }
  Eigen::Vector3d barycentric(Eigen::Index f, const Eigen::Vector2d& p) const {
    const Eigen::Vector2d a = uv_.row(F_(f, 0)), b = uv_.row(F_(f, 1)), c = uv_.row(F_(f, 2));
    const Eigen::Vector2d e1 = b - a, e2 = c - a, d = p - a;
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(det) < 1e-300) return Eigen::Vector3d(-1, -1, -1);
    const double l1 = (d.x() * e2.y() - d.y() * e2.x()) / det;
    const double l2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
    return {1 - l1 - l2, l1, l2};
  }
  static Eigen::Vector3d clamp(Eigen::Vector3d b) {
    b = b.cwiseMax(0.0);
    const double s = b.sum();
    return s > 0 ? Eigen::Vector3d(b / s) : Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
  }

  const Eigen::MatrixX2d& uv_;
  const Eigen::MatrixX3i& F_;
  int cells_ = 1;
  std::vector<std::vector<int>> grid_;
};

// Monotone map of far arc fractions to near arc fractions through the matched samples: far
// sample k goes to the mean near fraction of its pairs; the junction stays fixed; strictly
// increasing so that far boundary vertices stay distinct and in order on the circle.
std::vector<double> far_to_near_nodes(const CyclicMatch& match, const OutlineSamples& near,
                                      const OutlineSamples& far) {
  const size_t m = far.arc.size();
  std::vector<double> sum(m, 0.0), count(m, 0.0);
  for (const auto& [i, k] : match.pairs) {
    sum[static_cast<size_t>(k)] += near.arc[static_cast<size_t>(i)];
    count[static_cast<size_t>(k)] += 1;
  }
  std::vector<double> y(m + 1, 0.0);
  for (size_t k = 1; k < m; ++k) y[k] = count[k] > 0 ? sum[k] / count[k] : far.arc[k];
  y[m] = 1.0;
  const double gap = 1e-4 / static_cast<double>(m);
  for (size_t k = 1; k < m; ++k) y[k] = std::max(y[k], y[k - 1] + gap);
  for (size_t k = m - 1; k >= 1; --k) y[k] = std::min(y[k], y[k + 1] - gap);
  return y;
}

double interpolate_nodes(const std::vector<double>& y, double t) {
  const size_t m = y.size() - 1;
  const double x = t * static_cast<double>(m);
  const size_t k = std::min(static_cast<size_t>(x), m - 1);
  const double a = x - static_cast<double>(k);
  return (1 - a) * y[k] + a * y[k + 1];
}

}  // namespace

TwinSide twin_side(const PartResult& part, const Eigen::MatrixX2d& drawing_coords,
                   const Eigen::Vector2d& junction) {
  return TwinSide{part.mesh, part.mirror, drawing_coords, junction};
}

MirrorHalves split_mirror_halves(const TriMesh& mesh, const std::vector<int>& mirror) {
  MirrorHalves out;
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  if (static_cast<Eigen::Index>(mirror.size()) != nv || nf == 0) {
    out.error = "mirror map and mesh disagree in size, or the mesh is empty";
    return out;
  }
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= nv) {
    out.error = "face index out of range";
    return out;
  }
  for (int m : mirror)
    if (m < 0 || m >= nv) {
      out.error = "mirror index out of range";
      return out;
    }
  auto on_seam = [&](int v) { return mirror[static_cast<size_t>(v)] == v; };

  std::unordered_map<std::int64_t, int> face_of;  // directed edge -> face
  face_of.reserve(static_cast<size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c)
      if (!face_of.emplace(edge_key(mesh.F(f, c), mesh.F(f, (c + 1) % 3)), static_cast<int>(f))
               .second) {
        out.error = "the mesh is not an oriented manifold";
        return out;
      }
  auto third = [&](int f, int a, int b) {
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c);
      if (v != a && v != b) return v;
    }
    return -1;
  };

  // A seam edge joins two seam vertices and separates a face from its mirror image.
  std::unordered_map<std::int64_t, char> seam_edge;
  std::vector<std::vector<int>> seam_next(static_cast<size_t>(nv));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
      if (!on_seam(a) || !on_seam(b) || a > b) continue;
      const auto g = face_of.find(edge_key(b, a));
      if (g == face_of.end()) {
        out.error = "the mesh is not closed";
        return out;
      }
      const int x = third(static_cast<int>(f), a, b), y = third(g->second, a, b);
      if (x == y || mirror[static_cast<size_t>(x)] != y) continue;
      seam_edge[edge_key(a, b)] = 1;
      seam_next[static_cast<size_t>(a)].push_back(b);
      seam_next[static_cast<size_t>(b)].push_back(a);
    }
  int start = -1, seam_count = 0;
  for (int v = 0; v < nv; ++v) {
    if (!on_seam(v)) continue;
    ++seam_count;
    if (seam_next[static_cast<size_t>(v)].size() != 2) {
      out.error = "the seam is not a single closed curve";
      return out;
    }
    if (start < 0) start = v;
  }
  if (seam_count < 3) {
    out.error = "the mesh has no symmetry curve";
    return out;
  }
  for (int prev = -1, v = start;;) {
    out.seam.push_back(v);
    const auto& nb = seam_next[static_cast<size_t>(v)];
    const int next = nb[0] != prev ? nb[0] : nb[1];
    prev = v;
    v = next;
    if (v == start) break;
    if (static_cast<int>(out.seam.size()) > seam_count) break;
  }
  if (static_cast<int>(out.seam.size()) != seam_count) {
    out.error = "the seam is not a single closed curve";
    return out;
  }
  if (polygon::signed_area(seam_polyline(mesh, out.seam)) < 0)
    std::reverse(out.seam.begin(), out.seam.end());

  // Flood the faces across non-seam edges.
  std::vector<int> component(static_cast<size_t>(nf), -1);
  int components = 0;
  for (Eigen::Index seed = 0; seed < nf; ++seed) {
    if (component[static_cast<size_t>(seed)] >= 0) continue;
    std::vector<int> stack{static_cast<int>(seed)};
    component[static_cast<size_t>(seed)] = components;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int c = 0; c < 3; ++c) {
        const int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
        if (seam_edge.count(edge_key(std::min(a, b), std::max(a, b)))) continue;
        const auto g = face_of.find(edge_key(b, a));
        if (g == face_of.end()) {
          out.error = "the mesh is not closed";
          return out;
        }
        if (component[static_cast<size_t>(g->second)] < 0) {
          component[static_cast<size_t>(g->second)] = components;
          stack.push_back(g->second);
        }
      }
    }
    ++components;
  }
  if (components != 2) {
    out.error = "the seam does not split the mesh into two halves";
    return out;
  }
  // Which component runs along the seam order: the one holding directed edge seam[0] -> seam[1].
  const int along = component[static_cast<size_t>(face_of.at(edge_key(out.seam[0], out.seam[1])))];
  std::array<std::vector<int>, 2> rows;
  for (Eigen::Index f = 0; f < nf; ++f)
    rows[component[static_cast<size_t>(f)] == along ? 0 : 1].push_back(static_cast<int>(f));
  for (int h = 0; h < 2; ++h) {
    out.faces[static_cast<size_t>(h)].resize(
        static_cast<Eigen::Index>(rows[static_cast<size_t>(h)].size()), 3);
    for (size_t r = 0; r < rows[static_cast<size_t>(h)].size(); ++r)
      out.faces[static_cast<size_t>(h)].row(static_cast<Eigen::Index>(r)) =
          mesh.F.row(rows[static_cast<size_t>(h)][r]);
  }
  return out;
}

TwinTransfer transfer_twin_texture(const TwinSide& near, const TwinSide& far,
                                   const TwinTransferOptions& options) {
  TwinTransfer out;
  for (const TwinSide* side : {&near, &far})
    if (side->drawing_coords.rows() != side->mesh.V.rows()) {
      out.error = "one drawing coordinate per vertex expected";
      return out;
    }
  if (options.outline_samples < 8) {
    out.error = "at least 8 outline samples are needed";
    return out;
  }
  const MirrorHalves near_halves = split_mirror_halves(near.mesh, near.mirror);
  if (!near_halves.ok()) {
    out.error = "near twin: " + near_halves.error;
    return out;
  }
  const MirrorHalves far_halves = split_mirror_halves(far.mesh, far.mirror);
  if (!far_halves.ok()) {
    out.error = "far twin: " + far_halves.error;
    return out;
  }

  // 1. Symmetry curves, resampled from the junctions, and their IDSC correspondence.
  const auto near_poly = seam_polyline(near.mesh, near_halves.seam);
  const auto far_poly = seam_polyline(far.mesh, far_halves.seam);
  const int n = options.outline_samples;
  const OutlineSamples near_samples = sample_closed_outline(near_poly, near.junction, n);
  const OutlineSamples far_samples = sample_closed_outline(far_poly, far.junction, n);
  if (near_samples.points.empty() || far_samples.points.empty()) {
    out.error = "a symmetry curve is degenerate";
    return out;
  }
  if (polygon::find_self_intersection(near_samples.points) ||
      polygon::find_self_intersection(far_samples.points)) {
    out.error = "a symmetry curve projects onto a self-intersecting outline";
    return out;
  }
  const Eigen::MatrixXd near_idsc = inner_distance_shape_contexts(
      near_samples.points, inner_distances(near_samples.points), options.shape_context);
  const Eigen::MatrixXd far_idsc = inner_distance_shape_contexts(
      far_samples.points, inner_distances(far_samples.points), options.shape_context);
  auto nearest_sample = [](const OutlineSamples& s, const Eigen::Vector2d& p) {
    int best = 0;
    for (int k = 1; k < static_cast<int>(s.points.size()); ++k)
      if ((s.points[static_cast<size_t>(k)] - p).squaredNorm() <
          (s.points[static_cast<size_t>(best)] - p).squaredNorm())
        best = k;
    return best;
  };
  std::vector<std::pair<int, int>> anchors{{0, 0}};
  for (const auto& [pn, pf] : options.key_pairs)
    anchors.emplace_back(nearest_sample(near_samples, pn), nearest_sample(far_samples, pf));
  std::sort(anchors.begin() + 1, anchors.end());
  anchors.erase(std::unique(anchors.begin(), anchors.end()), anchors.end());
  const CyclicMatch match =
      match_cyclic_sequences(chi_square_costs(near_idsc, far_idsc), anchors, options.matching);
  if (!match.ok()) {
    out.error = match.error;
    return out;
  }
  out.match_cost = match.cost;
  for (const auto& [i, k] : match.pairs)
    out.correspondences.push_back({i, k, near_samples.points[static_cast<size_t>(i)],
                                   far_samples.points[static_cast<size_t>(k)]});

  // 2-3. Boundary angles: near by arc length; far at the angles of its matched near points.
  const std::vector<double> near_t = seam_fractions(near_poly, near_samples);
  const std::vector<double> far_t = seam_fractions(far_poly, far_samples);
  const std::vector<double> nodes = far_to_near_nodes(match, near_samples, far_samples);
  std::vector<double> far_target(far_t.size());
  for (size_t k = 0; k < far_t.size(); ++k) far_target[k] = interpolate_nodes(nodes, far_t[k]);

  out.far_coords = far.drawing_coords;
  std::vector<int> boundary;
  std::vector<double> angles;
  for (int h = 0; h < 2; ++h) {
    const size_t hs = static_cast<size_t>(h);
    half_boundary(near_halves.seam, near_t, near_t, h, boundary, angles);
    const DiscParameterization near_param(near.mesh.V, near_halves.faces[hs], boundary,
                                          options.disc);
    const DiscMap near_disc = near_param.map(angles);
    if (!near_disc.ok()) {
      out.error = "near twin: " + near_disc.error;
      return out;
    }
    out.near_flips[hs] = near_disc.flipped_triangles;

    // 4. The far half on the circle, first by arc length, then at the matched angles.
    half_boundary(far_halves.seam, far_t, far_t, h, boundary, angles);
    const DiscParameterization far_param(far.mesh.V, far_halves.faces[hs], boundary, options.disc);
    const DiscMap far_initial = far_param.map(angles);
    half_boundary(far_halves.seam, far_t, far_target, h, boundary, angles);
    const DiscMap far_disc = far_param.map(angles);
    if (!far_initial.ok() || !far_disc.ok()) {
      out.error = "far twin: " + (far_initial.ok() ? far_disc.error : far_initial.error);
      return out;
    }
    out.far_initial_flips[hs] = far_initial.flipped_triangles;
    out.far_flips[hs] = far_disc.flipped_triangles;

    // 5. Every far vertex of this half takes the near coordinates at its place in the near disc.
    const DiscLocator locator(near_disc.uv, near_halves.faces[hs]);
    std::vector<char> done(static_cast<size_t>(far.mesh.V.rows()), 0);
    for (Eigen::Index f = 0; f < far_halves.faces[hs].rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int v = far_halves.faces[hs](f, c);
        if (done[static_cast<size_t>(v)] || far.mirror[static_cast<size_t>(v)] == v) continue;
        done[static_cast<size_t>(v)] = 1;
        Eigen::Vector3d bary;
        bool inside = true;
        const int face = locator.locate(far_disc.uv.row(v).transpose(), bary, inside);
        if (!inside) ++out.far_vertices_outside;
        const Eigen::Vector3i tri = near_halves.faces[hs].row(face);
        out.far_coords.row(v) = bary(0) * near.drawing_coords.row(tri(0)) +
                                bary(1) * near.drawing_coords.row(tri(1)) +
                                bary(2) * near.drawing_coords.row(tri(2));
      }
  }

  // Seam vertices: along the near seam at the matched arc fraction.
  std::vector<size_t> near_order(near_t.size());
  for (size_t k = 0; k < near_order.size(); ++k) near_order[k] = k;
  std::stable_sort(near_order.begin(), near_order.end(),
                   [&](size_t a, size_t b) { return near_t[a] < near_t[b]; });
  for (size_t k = 0; k < far_halves.seam.size(); ++k) {
    const double t = far_target[k];
    size_t hi = 0;
    while (hi < near_order.size() && near_t[near_order[hi]] <= t) ++hi;
    const size_t a = near_order[(hi + near_order.size() - 1) % near_order.size()];
    const size_t b = near_order[hi % near_order.size()];
    double ta = near_t[a], tb = near_t[b];
    if (hi == 0) ta -= 1.0;
    if (hi == near_order.size()) tb += 1.0;
    const double w = tb > ta ? (t - ta) / (tb - ta) : 0.0;
    out.far_coords.row(far_halves.seam[k]) =
        (1 - w) * near.drawing_coords.row(near_halves.seam[a]) +
        w * near.drawing_coords.row(near_halves.seam[b]);
  }
  return out;
}

}  // namespace cs
