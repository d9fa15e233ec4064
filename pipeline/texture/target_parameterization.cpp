#include "pipeline/texture/target_parameterization.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <numeric>
#include <unordered_map>

namespace cs {

namespace {

double face_area(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, int f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

// Grows topological discs over the flagged faces: a face joins when it shares two edges with the
// patch, or one edge and its third vertex is not yet on the patch (no pinch, no handle).
std::vector<std::vector<int>> grow_disc_patches(const Eigen::MatrixX3i& F,
                                                const Eigen::MatrixX3i& adjacency,
                                                const std::vector<std::uint8_t>& in_target,
                                                int num_vertices, int max_faces) {
  std::vector<int> patch_of(static_cast<size_t>(F.rows()), -1);
  std::vector<int> vertex_faces(static_cast<size_t>(num_vertices), 0);
  std::vector<std::vector<int>> patches;
  auto eligible = [&](int g) { return g >= 0 && in_target[g] && patch_of[g] < 0; };
  for (int seed = 0; seed < F.rows(); ++seed) {
    if (!eligible(seed)) continue;
    const int id = static_cast<int>(patches.size());
    std::vector<int> patch;
    std::deque<int> queue{seed};
    bool first = true;
    while (!queue.empty() && static_cast<int>(patch.size()) < max_faces) {
      const int f = queue.front();
      queue.pop_front();
      if (!eligible(f)) continue;
      int shared = 0, shared_edge = -1;
      for (int k = 0; k < 3; ++k) {
        if (adjacency(f, k) >= 0 && patch_of[adjacency(f, k)] == id) {
          ++shared;
          shared_edge = k;
        }
      }
      bool ok = first;
      if (shared == 2) ok = true;
      if (shared == 1) ok = vertex_faces[F(f, (shared_edge + 2) % 3)] == 0;
      if (!ok) continue;
      first = false;
      patch_of[f] = id;
      patch.push_back(f);
      for (int k = 0; k < 3; ++k) {
        ++vertex_faces[F(f, k)];
        if (eligible(adjacency(f, k))) queue.push_back(adjacency(f, k));
      }
    }
    for (int f : patch)
      for (int k = 0; k < 3; ++k) vertex_faces[F(f, k)] = 0;
    patches.push_back(std::move(patch));
  }
  return patches;
}

// Tutte embedding (mean-value weights, boundary on the unit circle by arc length). Returns
// per-corner 2D positions, #faces x 6 (x0 y0 x1 y1 x2 y2), or empty when the patch has no
// single boundary loop.
Eigen::MatrixXd tutte_chart(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                            const Eigen::MatrixX3i& adjacency, const std::vector<int>& faces) {
  std::unordered_map<int, int> local;
  std::vector<int> global;
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (local.emplace(F(f, k), static_cast<int>(global.size())).second) global.push_back(F(f, k));
  std::unordered_map<int, char> member;
  for (int f : faces) member[f] = 1;
  const int n = static_cast<int>(global.size());
  std::vector<int> next(static_cast<size_t>(n), -1);
  int boundary_edges = 0, start = -1;
  for (int f : faces) {
    for (int k = 0; k < 3; ++k) {
      const int g = adjacency(f, k);
      if (g >= 0 && member.count(g)) continue;
      const int a = local[F(f, k)], b = local[F(f, (k + 1) % 3)];
      if (next[a] != -1) return {};
      next[a] = b;
      ++boundary_edges;
      start = a;
    }
  }
  if (start < 0) return {};
  std::vector<int> loop;
  for (int v = start; loop.empty() || v != start; v = next[v]) {
    if (v < 0 || static_cast<int>(loop.size()) > boundary_edges) return {};
    loop.push_back(v);
  }
  if (static_cast<int>(loop.size()) != boundary_edges) return {};

  Eigen::MatrixX2d X = Eigen::MatrixX2d::Zero(n, 2);
  std::vector<char> fixed(static_cast<size_t>(n), 0);
  std::vector<double> arc(loop.size() + 1, 0.0);
  for (size_t i = 0; i < loop.size(); ++i) {
    const int a = global[loop[i]], b = global[loop[(i + 1) % loop.size()]];
    arc[i + 1] = arc[i] + std::max((V.row(a) - V.row(b)).norm(), 1e-12);
  }
  for (size_t i = 0; i < loop.size(); ++i) {
    const double t = 2.0 * M_PI * arc[i] / arc.back();
    X(loop[i], 0) = std::cos(t);
    X(loop[i], 1) = std::sin(t);
    fixed[loop[i]] = 1;
  }
  // Unknowns: interior vertices.
  std::vector<int> unknown(static_cast<size_t>(n), -1);
  int num_unknown = 0;
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) unknown[i] = num_unknown++;
  if (num_unknown > 0) {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(num_unknown, 2);
    for (int f : faces) {
      for (int k = 0; k < 3; ++k) {
        const int i = local[F(f, k)], j = local[F(f, (k + 1) % 3)], l = local[F(f, (k + 2) % 3)];
        if (fixed[i]) continue;
        const Eigen::Vector3d pi = V.row(global[i]), pj = V.row(global[j]), pl = V.row(global[l]);
        const double dj = std::max((pj - pi).norm(), 1e-12), dl = std::max((pl - pi).norm(), 1e-12);
        const double cos_angle = std::clamp((pj - pi).dot(pl - pi) / (dj * dl), -1.0, 1.0);
        const double half_tan = std::tan(0.5 * std::acos(cos_angle));
        for (const auto& [other, length] : {std::pair{j, dj}, std::pair{l, dl}}) {
          const double w = half_tan / length + 1e-12;
          triplets.emplace_back(unknown[i], unknown[i], w);
          if (fixed[other])
            rhs.row(unknown[i]) += w * X.row(other);
          else
            triplets.emplace_back(unknown[i], unknown[other], -w);
        }
      }
    }
    Eigen::SparseMatrix<double> A(num_unknown, num_unknown);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> solver;
    solver.compute(A);
    if (solver.info() != Eigen::Success) return {};
    const Eigen::MatrixXd sol = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !sol.allFinite()) return {};
    for (int i = 0; i < n; ++i)
      if (!fixed[i]) X.row(i) = sol.row(unknown[i]);
  }
  Eigen::MatrixXd corners(static_cast<Eigen::Index>(faces.size()), 6);
  for (size_t r = 0; r < faces.size(); ++r)
    for (int k = 0; k < 3; ++k) {
      corners(static_cast<Eigen::Index>(r), 2 * k) = X(local[F(faces[r], k)], 0);
      corners(static_cast<Eigen::Index>(r), 2 * k + 1) = X(local[F(faces[r], k)], 1);
    }
  return corners;
}

double corner_area(const Eigen::MatrixXd& c, Eigen::Index r) {
  return 0.5 *
         ((c(r, 2) - c(r, 0)) * (c(r, 5) - c(r, 1)) - (c(r, 4) - c(r, 0)) * (c(r, 3) - c(r, 1)));
}

// As-rigid-as-possible relaxation with a free boundary (Liu et al. 2008, local/global), started
// from the Tutte map: evens out the texel density that a circle boundary squeezes. Returns the
// relaxed corners, or the input when a face would flip (the Tutte map is kept then).
Eigen::MatrixXd arap_relax(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                           const std::vector<int>& faces, const Eigen::MatrixXd& tutte,
                           int iterations) {
  const Eigen::Index nf = static_cast<Eigen::Index>(faces.size());
  if (nf < 2 || iterations <= 0) return tutte;
  std::unordered_map<int, int> local;
  std::vector<int> global;
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (local.emplace(F(f, k), static_cast<int>(global.size())).second) global.push_back(F(f, k));
  const int n = static_cast<int>(global.size());
  Eigen::MatrixX2d U(n, 2);
  for (Eigen::Index r = 0; r < nf; ++r)
    for (int k = 0; k < 3; ++k)
      U.row(local[F(faces[r], k)]) << tutte(r, 2 * k), tutte(r, 2 * k + 1);
  // Per face: isometric 2D corners and cotangent weights of the edge opposite each corner.
  std::vector<std::array<Eigen::Vector2d, 3>> iso(static_cast<size_t>(nf));
  std::vector<std::array<double, 3>> cot(static_cast<size_t>(nf));
  for (Eigen::Index r = 0; r < nf; ++r) {
    const Eigen::Vector3d a = V.row(F(faces[r], 0)), b = V.row(F(faces[r], 1)),
                          c = V.row(F(faces[r], 2));
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const double l1 = std::max(e1.norm(), 1e-12);
    const Eigen::Vector3d x = e1 / l1;
    const Eigen::Vector3d nrm = e1.cross(e2);
    const Eigen::Vector3d y = nrm.cross(x).normalized();
    iso[r] = {Eigen::Vector2d::Zero(), Eigen::Vector2d(l1, 0),
              Eigen::Vector2d(e2.dot(x), e2.dot(y))};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = iso[r][k], q = iso[r][(k + 1) % 3], o = iso[r][(k + 2) % 3];
      const Eigen::Vector2d u = p - o, v = q - o;
      const double cross = std::abs(u.x() * v.y() - u.y() * v.x());
      cot[r][k] = std::clamp(u.dot(v) / std::max(cross, 1e-12), -5.0, 50.0);  // edge (k, k+1)
    }
  }
  // Global matrix: cotangent Laplacian, a tiny diagonal term fixing the translation.
  std::vector<Eigen::Triplet<double>> triplets;
  for (Eigen::Index r = 0; r < nf; ++r)
    for (int k = 0; k < 3; ++k) {
      const int i = local[F(faces[r], k)], j = local[F(faces[r], (k + 1) % 3)];
      const double w = std::max(cot[r][k], 1e-6);
      triplets.emplace_back(i, i, w);
      triplets.emplace_back(j, j, w);
      triplets.emplace_back(i, j, -w);
      triplets.emplace_back(j, i, -w);
    }
  for (int i = 0; i < n; ++i) triplets.emplace_back(i, i, 1e-8);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) return tutte;
  // Start at the 3D scale.
  double area3 = 0, area2 = 0;
  for (Eigen::Index r = 0; r < nf; ++r) {
    const auto& t = iso[r];
    area3 += 0.5 * std::abs((t[1] - t[0]).x() * (t[2] - t[0]).y() -
                            (t[2] - t[0]).x() * (t[1] - t[0]).y());
    area2 += std::abs(corner_area(tutte, r));
  }
  U *= std::sqrt(area3 / std::max(area2, 1e-300));
  for (int it = 0; it < iterations; ++it) {
    std::vector<Eigen::Matrix2d> rotations(static_cast<size_t>(nf));
    for (Eigen::Index r = 0; r < nf; ++r) {
      Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
      for (int k = 0; k < 3; ++k) {
        const int i = local[F(faces[r], k)], j = local[F(faces[r], (k + 1) % 3)];
        const Eigen::Vector2d du = (U.row(i) - U.row(j)).transpose(),
                              dx = iso[r][k] - iso[r][(k + 1) % 3];
        S += std::max(cot[r][k], 1e-6) * du * dx.transpose();
      }
      Eigen::JacobiSVD<Eigen::Matrix2d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix2d R = svd.matrixU() * svd.matrixV().transpose();
      if (R.determinant() < 0) {
        Eigen::Matrix2d Uf = svd.matrixU();
        Uf.col(1) *= -1;
        R = Uf * svd.matrixV().transpose();
      }
      rotations[r] = R;
    }
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n, 2);
    for (Eigen::Index r = 0; r < nf; ++r)
      for (int k = 0; k < 3; ++k) {
        const int i = local[F(faces[r], k)], j = local[F(faces[r], (k + 1) % 3)];
        const Eigen::Vector2d b =
            std::max(cot[r][k], 1e-6) * rotations[r] * (iso[r][k] - iso[r][(k + 1) % 3]);
        rhs.row(i) += b.transpose();
        rhs.row(j) -= b.transpose();
      }
    rhs += 1e-8 * U;
    const Eigen::MatrixX2d next = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !next.allFinite()) return tutte;
    U = next;
  }
  Eigen::MatrixXd out(nf, 6);
  for (Eigen::Index r = 0; r < nf; ++r)
    for (int k = 0; k < 3; ++k) {
      out(r, 2 * k) = U(local[F(faces[r], k)], 0);
      out(r, 2 * k + 1) = U(local[F(faces[r], k)], 1);
    }
  for (Eigen::Index r = 0; r < nf; ++r)
    if (corner_area(out, r) <= 0) return tutte;  // a flip: keep the bijective Tutte map
  return out;
}

// Shelf packing of (w, h) boxes into width x height; false when they do not fit.
bool shelf_pack(const std::vector<cv::Size>& sizes, int width, int height,
                std::vector<cv::Point>& origins, int& used_height) {
  std::vector<int> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return sizes[a].height > sizes[b].height; });
  origins.assign(sizes.size(), cv::Point());
  int x = 0, y = 0, shelf = 0;
  for (int i : order) {
    if (sizes[i].width > width) return false;
    if (x + sizes[i].width > width) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    origins[i] = {x, y};
    x += sizes[i].width;
    shelf = std::max(shelf, sizes[i].height);
    if (y + shelf > height) return false;
  }
  used_height = y + shelf;
  return true;
}

// Density of the drawing's texels (per unit length) on the source faces touching the target:
// their median; from the atlas size, with a warning, when there are none.
double source_density(const TexturedMesh& input, const std::vector<std::uint8_t>& faces,
                      std::vector<std::string>& warnings) {
  const auto& V = input.mesh.V;
  const auto& F = input.mesh.F;
  const int W = input.texture.cols, H = input.texture.rows;
  std::vector<char> touches(static_cast<size_t>(V.rows()), 0);
  for (int f = 0; f < F.rows(); ++f)
    if (faces[f])
      for (int k = 0; k < 3; ++k) touches[F(f, k)] = 1;
  std::vector<double> densities;
  for (int f = 0; f < F.rows(); ++f) {
    if (faces[f] || !(touches[F(f, 0)] || touches[F(f, 1)] || touches[F(f, 2)])) continue;
    const Eigen::Vector2d a = input.uv.row(input.face_uv(f, 0)),
                          b = input.uv.row(input.face_uv(f, 1)),
                          c = input.uv.row(input.face_uv(f, 2));
    const double texel_area =
        0.5 * std::abs((b - a).x() * (c - a).y() - (c - a).x() * (b - a).y()) * W * H;
    const double area = face_area(V, F, f);
    if (area > 0 && texel_area > 0) densities.push_back(std::sqrt(texel_area / area));
  }
  if (densities.empty()) {
    double total = 0;
    for (int f = 0; f < F.rows(); ++f) total += face_area(V, F, f);
    warnings.push_back(
        "target parameterisation: no source faces around the target; density "
        "from the atlas size");
    return total > 0 ? std::sqrt(0.5 * W * H / total) : 1.0;
  }
  std::nth_element(densities.begin(), densities.begin() + densities.size() / 2, densities.end());
  return densities[densities.size() / 2];
}

struct Chart {
  std::vector<int> faces;
  Eigen::MatrixXd corners;  // unit-circle Tutte positions per corner
  double stretch = 0;       // 3D length per chart unit that the quantile face needs
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
};

// One chart per patch: Tutte, then ARAP; a patch that is not a disc after all (should not
// happen) becomes one chart per face, with a warning.
std::vector<Chart> map_patches(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                               const Eigen::MatrixX3i& adjacency,
                               const std::vector<std::vector<int>>& patches, int arap_iterations,
                               std::vector<std::string>& warnings) {
  std::vector<Chart> charts;
  for (const auto& patch : patches) {
    Chart c;
    c.faces = patch;
    c.corners = tutte_chart(V, F, adjacency, patch);
    if (c.corners.rows() > 0) c.corners = arap_relax(V, F, patch, c.corners, arap_iterations);
    if (c.corners.rows() == 0) {
      for (int f : patch) {
        Chart single;
        single.faces = {f};
        single.corners = tutte_chart(V, F, Eigen::MatrixX3i::Constant(F.rows(), 3, -1), {f});
        charts.push_back(std::move(single));
      }
      warnings.push_back("target parameterisation: a patch was not a disc; split per face");
      continue;
    }
    charts.push_back(std::move(c));
  }
  return charts;
}

// The chart's stretch (the coverage quantile of its faces' 3D / chart length ratio, by area) and
// its bounding box in chart units.
void measure_chart(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, double coverage_quantile,
                   Chart& c) {
  std::vector<std::pair<double, double>> stretch_area;
  double total = 0;
  for (Eigen::Index r = 0; r < c.corners.rows(); ++r) {
    const double a3 = face_area(V, F, c.faces[r]), a2 = std::abs(corner_area(c.corners, r));
    stretch_area.emplace_back(a2 > 1e-300 ? std::sqrt(a3 / a2) : 0.0, a3);
    total += a3;
  }
  std::sort(stretch_area.begin(), stretch_area.end());
  double acc = 0;
  c.stretch = stretch_area.back().first;
  for (const auto& [s, a] : stretch_area) {
    acc += a;
    if (acc >= coverage_quantile * total) {
      c.stretch = s;
      break;
    }
  }
  c.xmin = c.ymin = 1e300;
  c.xmax = c.ymax = -1e300;
  for (Eigen::Index r = 0; r < c.corners.rows(); ++r)
    for (int k = 0; k < 3; ++k) {
      c.xmin = std::min(c.xmin, c.corners(r, 2 * k));
      c.xmax = std::max(c.xmax, c.corners(r, 2 * k));
      c.ymin = std::min(c.ymin, c.corners(r, 2 * k + 1));
      c.ymax = std::max(c.ymax, c.corners(r, 2 * k + 1));
    }
}

// Where the charts go: per chart its texel rectangle's size and origin (relative to the free
// space), at density * scale_factor.
struct ChartLayout {
  double scale_factor = 1.0;
  std::vector<cv::Point> origins;
  std::vector<cv::Size> sizes;
  int used_height = 0;
};

// Packs the charts into free_rect (an empty one: `width` wide, unbounded), lowering the density
// by 10% a try until they fit (with a warning); false when 60 tries do not fit.
bool lay_out_charts(const std::vector<Chart>& charts, double density, const cv::Rect& free_rect,
                    int width, int pad, ChartLayout& layout, std::vector<std::string>& warnings) {
  const bool grow = free_rect.area() <= 0;
  for (int attempt = 0;; ++attempt) {
    layout.sizes.clear();
    for (const auto& c : charts) {
      const double s = density * layout.scale_factor * c.stretch;
      layout.sizes.emplace_back(static_cast<int>(std::ceil((c.xmax - c.xmin) * s)) + 2 * pad + 1,
                                static_cast<int>(std::ceil((c.ymax - c.ymin) * s)) + 2 * pad + 1);
    }
    const int pack_width = grow ? width : free_rect.width;
    const int pack_height = grow ? (1 << 30) : free_rect.height;
    if (shelf_pack(layout.sizes, pack_width, pack_height, layout.origins, layout.used_height))
      break;
    if (attempt > 60) {
      warnings.push_back("target parameterisation: charts do not fit the free atlas space");
      return false;
    }
    layout.scale_factor *= 0.9;
  }
  if (layout.scale_factor < 1.0) {
    warnings.push_back("target parameterisation: free atlas space too small; target texels " +
                       std::to_string(1.0 / layout.scale_factor).substr(0, 4) +
                       "x coarser than the drawing's");
  }
  return true;
}

// Gives each chart's faces new uv rows inside its rectangle (offset: the free space's first
// texel; the atlas W x atlas_h) and records the charts in out.
void assign_chart_uvs(const Eigen::MatrixX3i& F, const std::vector<Chart>& charts,
                      const ChartLayout& layout, double density, int pad, cv::Point offset, int W,
                      int atlas_h, TargetParameterization& out) {
  std::vector<Eigen::Vector2d> new_uv;
  for (size_t ci = 0; ci < charts.size(); ++ci) {
    const auto& c = charts[ci];
    const double s = density * layout.scale_factor * c.stretch;
    TargetChart chart;
    chart.faces = c.faces;
    chart.rect = cv::Rect(offset + layout.origins[ci], layout.sizes[ci]);
    std::unordered_map<int, int> vertex_uv;
    for (size_t r = 0; r < c.faces.size(); ++r) {
      const int f = c.faces[r];
      for (int k = 0; k < 3; ++k) {
        const auto [it, added] =
            vertex_uv.emplace(F(f, k), static_cast<int>(out.mesh.uv.rows() + new_uv.size()));
        if (added) {
          const double x = chart.rect.x + pad + 0.5 +
                           (c.corners(static_cast<Eigen::Index>(r), 2 * k) - c.xmin) * s;
          const double y = chart.rect.y + pad + 0.5 +
                           (c.ymax - c.corners(static_cast<Eigen::Index>(r), 2 * k + 1)) * s;
          new_uv.emplace_back(x / W, 1.0 - y / atlas_h);
        }
        out.mesh.face_uv(f, k) = it->second;
      }
    }
    out.charts.push_back(std::move(chart));
  }
  const Eigen::Index old_rows = out.mesh.uv.rows();
  out.mesh.uv.conservativeResize(old_rows + static_cast<Eigen::Index>(new_uv.size()), 2);
  for (size_t i = 0; i < new_uv.size(); ++i)
    out.mesh.uv.row(old_rows + static_cast<Eigen::Index>(i)) = new_uv[i];
}

}  // namespace

TargetParameterization parameterize_target(const TexturedMesh& input,
                                           const std::vector<std::uint8_t>& faces,
                                           const cv::Rect& free_rect,
                                           const TargetParameterizationOptions& options) {
  TargetParameterization out;
  out.mesh = input;
  out.mesh.texture = input.texture.clone();  // cv::Mat copies share pixels; the input stays as is
  const auto& V = input.mesh.V;
  const auto& F = input.mesh.F;
  if (static_cast<Eigen::Index>(faces.size()) != F.rows() || input.texture.empty()) {
    out.warnings.push_back("target parameterisation: face flags or texture missing; nothing done");
    return out;
  }
  const int W = input.texture.cols, H = input.texture.rows;
  const Eigen::MatrixX3i adjacency = face_adjacency(F);
  // Density of the drawing's texels on the source faces touching the target, unless given.
  const double density = options.texels_per_unit <= 0 ? source_density(input, faces, out.warnings)
                                                      : options.texels_per_unit;

  const auto patches = grow_disc_patches(F, adjacency, faces, static_cast<int>(V.rows()),
                                         std::max(1, options.max_chart_faces));
  std::vector<Chart> charts =
      map_patches(V, F, adjacency, patches, options.arap_iterations, out.warnings);
  for (auto& c : charts) measure_chart(V, F, options.coverage_quantile, c);

  const int pad = options.padding;
  ChartLayout layout;
  if (!lay_out_charts(charts, density, free_rect, W, pad, layout, out.warnings)) {
    out.charts.clear();
    return out;
  }
  out.texels_per_unit = density * layout.scale_factor;

  // No free rectangle: the atlas grows at the bottom; the other uvs keep their texels.
  int atlas_h = H;
  cv::Point offset = free_rect.tl();
  if (free_rect.area() <= 0) {
    atlas_h = H + layout.used_height;
    cv::Mat grown(atlas_h, W, CV_8UC3, cv::Scalar::all(0));
    input.texture.copyTo(grown(cv::Rect(0, 0, W, H)));
    out.mesh.texture = grown;
    for (Eigen::Index i = 0; i < out.mesh.uv.rows(); ++i)
      out.mesh.uv(i, 1) = 1.0 - (1.0 - input.uv(i, 1)) * H / atlas_h;
    offset = {0, H};
  }
  assign_chart_uvs(F, charts, layout, density, pad, offset, W, atlas_h, out);
  return out;
}

}  // namespace cs
