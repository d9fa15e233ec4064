#include "pipeline/print/filament_quantisation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <unordered_map>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace cs {
namespace {

double face_area(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, int f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

int nearest_filament(const Eigen::Vector3d& lab, const std::vector<Eigen::Vector3d>& palette) {
  int best = 0;
  double best_d = 1e300;
  for (int k = 0; k < static_cast<int>(palette.size()); ++k) {
    const double d = (lab - palette[k]).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

struct Regions {
  std::vector<int> of_face;
  std::vector<FilamentRegion> list;
  // (region a, region b) with a < b -> shared border length in mm
  std::map<std::pair<int, int>, double> border;
};

Regions find_regions(const TexturedMesh& mesh, const Eigen::MatrixX3i& adjacency,
                     const std::vector<int>& label, const std::vector<double>& area_mm2,
                     double mm_per_unit) {
  const Eigen::MatrixX3d& V = mesh.mesh.V;
  const Eigen::MatrixX3i& F = mesh.mesh.F;
  const int nf = static_cast<int>(F.rows());
  Regions r;
  r.of_face.assign(nf, -1);
  std::vector<int> stack;
  for (int seed = 0; seed < nf; ++seed) {
    if (r.of_face[seed] >= 0) continue;
    const int id = static_cast<int>(r.list.size());
    r.list.push_back({});
    r.list.back().filament = label[seed];
    r.of_face[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int g : adjacency.row(f))
        if (g >= 0 && r.of_face[g] < 0 && label[g] == label[seed]) {
          r.of_face[g] = id;
          stack.push_back(g);
        }
    }
  }
  for (int f = 0; f < nf; ++f) {
    FilamentRegion& region = r.list[r.of_face[f]];
    ++region.faces;
    region.area_mm2 += area_mm2[f];
    for (int e = 0; e < 3; ++e) {
      const int g = adjacency(f, e);
      if (g < 0 || r.of_face[g] == r.of_face[f]) continue;
      const double len = (V.row(F(f, e)) - V.row(F(f, (e + 1) % 3))).norm() * mm_per_unit;
      region.perimeter_mm += len;
      if (r.of_face[f] < r.of_face[g]) r.border[{r.of_face[f], r.of_face[g]}] += len;
    }
  }
  return r;
}

// Morphological opening of every region on the surface, radius r = min_width / 2: faces
// farther than r from the region's border form its core; faces not within r (plus half a
// face) of the core are parts thinner than min_width (tails, thin arms) and are marked.
// Distances run over face centroids (mm); a border face starts at its centroid's distance
// to the border edge. Returns the number of faces marked.
int mark_thin_parts(const TexturedMesh& mesh, const Eigen::MatrixX3i& adjacency,
                    const std::vector<int>& region_of, const std::vector<Eigen::Vector3d>& c,
                    double mm_per_unit, double min_width, std::vector<char>* marked) {
  const int nf = static_cast<int>(region_of.size());
  const double r = min_width / 2;
  using Item = std::pair<double, int>;
  std::vector<double> to_border(nf, std::numeric_limits<double>::infinity());
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  double edge_sum = 0;
  int edge_count = 0;
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d a = mesh.mesh.V.row(mesh.mesh.F(f, e)).transpose() * mm_per_unit;
      const Eigen::Vector3d b =
          mesh.mesh.V.row(mesh.mesh.F(f, (e + 1) % 3)).transpose() * mm_per_unit;
      edge_sum += (b - a).norm();
      ++edge_count;
      const int g = adjacency(f, e);
      if (g < 0 || region_of[g] == region_of[f]) continue;
      const double t =
          std::clamp((c[f] - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
      const double d = (a + t * (b - a) - c[f]).norm();
      if (d < to_border[f]) {
        to_border[f] = d;
        queue.push({d, f});
      }
    }
  auto relax = [&](std::vector<double>& dist) {
    while (!queue.empty()) {
      const auto [d, f] = queue.top();
      queue.pop();
      if (d > dist[f]) continue;
      for (int g : adjacency.row(f)) {
        if (g < 0 || region_of[g] != region_of[f]) continue;
        const double nd = d + (c[g] - c[f]).norm();
        if (nd < dist[g]) {
          dist[g] = nd;
          queue.push({nd, g});
        }
      }
    }
  };
  relax(to_border);
  std::vector<double> to_core(nf, std::numeric_limits<double>::infinity());
  std::vector<char> has_border(*std::max_element(region_of.begin(), region_of.end()) + 1, 0);
  for (int f = 0; f < nf; ++f)
    if (std::isfinite(to_border[f])) has_border[region_of[f]] = 1;
  for (int f = 0; f < nf; ++f)
    if (to_border[f] >= r) {
      to_core[f] = 0;
      queue.push({0.0, f});
    }
  relax(to_core);
  const double reach = r + 0.5 * edge_sum / std::max(1, edge_count);
  int count = 0;
  for (int f = 0; f < nf; ++f)
    if (has_border[region_of[f]] && !(*marked)[f] && to_core[f] > reach) {
      (*marked)[f] = 1;
      ++count;
    }
  return count;
}
}  // namespace

Eigen::Vector3d srgb_to_lab(const std::array<std::uint8_t, 3>& srgb) {
  cv::Mat bgr(1, 1, CV_32FC3, cv::Scalar(srgb[2] / 255.0, srgb[1] / 255.0, srgb[0] / 255.0));
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  const cv::Vec3f v = lab.at<cv::Vec3f>(0, 0);
  return {v[0], v[1], v[2]};
}

double delta_e76(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2) {
  return (lab1 - lab2).norm();
}

cv::Mat lab_texture_of(const cv::Mat& bgr_texture) {
  cv::Mat f, lab;
  bgr_texture.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);
  return lab;
}

Eigen::Vector3d sample_face_lab(const TexturedMesh& mesh, const cv::Mat& lab_texture, int face,
                                double b1, double b2) {
  const double b0 = 1.0 - b1 - b2;
  const Eigen::Vector2d uv = b0 * mesh.uv.row(mesh.face_uv(face, 0)).transpose() +
                             b1 * mesh.uv.row(mesh.face_uv(face, 1)).transpose() +
                             b2 * mesh.uv.row(mesh.face_uv(face, 2)).transpose();
  const int col = std::clamp(static_cast<int>(uv.x() * lab_texture.cols), 0, lab_texture.cols - 1);
  const int row =
      std::clamp(static_cast<int>((1.0 - uv.y()) * lab_texture.rows), 0, lab_texture.rows - 1);
  const cv::Vec3f v = lab_texture.at<cv::Vec3f>(row, col);
  return {v[0], v[1], v[2]};
}

FilamentQuantisation quantise_to_filaments(const TexturedMesh& mesh,
                                           const std::vector<Filament>& filaments,
                                           const FilamentQuantisationOptions& options) {
  FilamentQuantisation out;
  const int nf = mesh.num_faces();
  if (filaments.size() < 2 || filaments.size() > 5) {
    out.error = "need 2 to 5 filaments, got " + std::to_string(filaments.size());
    return out;
  }
  if (nf == 0 || mesh.face_uv.rows() != nf || mesh.texture.empty() ||
      mesh.texture.type() != CV_8UC3) {
    out.error = "the mesh has no faces, no per-face UVs or no 8-bit colour texture";
    return out;
  }
  if (mesh.face_uv.minCoeff() < 0 || mesh.face_uv.maxCoeff() >= mesh.uv.rows() ||
      mesh.mesh.F.minCoeff() < 0 || mesh.mesh.F.maxCoeff() >= mesh.mesh.V.rows()) {
    out.error = "face or UV indices out of range";
    return out;
  }
  if (!(options.mm_per_unit > 0) || options.samples_per_edge < 1) {
    out.error = "mm_per_unit must be positive and samples_per_edge at least 1";
    return out;
  }
  std::vector<Eigen::Vector3d> palette;
  for (const Filament& f : filaments) palette.push_back(srgb_to_lab(f.srgb));

  const cv::Mat lab = lab_texture_of(mesh.texture);
  const int n = options.samples_per_edge;
  const int k = static_cast<int>(palette.size());
  std::vector<int> label(nf);
  std::vector<double> area_mm2(nf);
  out.face_lab.resize(nf);
  std::vector<int> votes(k);
  for (int f = 0; f < nf; ++f) {
    area_mm2[f] =
        face_area(mesh.mesh.V, mesh.mesh.F, f) * options.mm_per_unit * options.mm_per_unit;
    std::fill(votes.begin(), votes.end(), 0);
    Eigen::Vector3d sum(0, 0, 0);
    int count = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        const Eigen::Vector3d c =
            sample_face_lab(mesh, lab, f, (i + 1.0 / 3) / n, (j + 1.0 / 3) / n);
        sum += c;
        ++count;
        ++votes[nearest_filament(c, palette)];
      }
    out.face_lab[f] = sum / count;
    const int top = *std::max_element(votes.begin(), votes.end());
    int best = -1;
    double best_d = 1e300;
    for (int c = 0; c < k; ++c)  // ties go to the filament nearest the face's mean colour
      if (votes[c] == top && (out.face_lab[f] - palette[c]).squaredNorm() < best_d) {
        best_d = (out.face_lab[f] - palette[c]).squaredNorm();
        best = c;
      }
    label[f] = best;
  }

  const auto adjacency = face_adjacency(mesh.mesh.F);
  Regions regions = find_regions(mesh, adjacency, label, area_mm2, options.mm_per_unit);
  out.regions_before_cleanup = static_cast<int>(regions.list.size());
  auto too_small = [&](const FilamentRegion& r) {
    if (r.perimeter_mm <= 0) return false;  // covers a whole component: nothing to merge into
    return r.area_mm2 < options.min_region_area_mm2 ||
           2.0 * r.area_mm2 / r.perimeter_mm < options.min_region_width_mm;
  };
  std::vector<Eigen::Vector3d> centroid_mm(nf);
  for (int f = 0; f < nf; ++f)
    centroid_mm[f] = (mesh.mesh.V.row(mesh.mesh.F(f, 0)) + mesh.mesh.V.row(mesh.mesh.F(f, 1)) +
                      mesh.mesh.V.row(mesh.mesh.F(f, 2)))
                         .transpose() *
                     (options.mm_per_unit / 3.0);
  for (int pass = 0; pass < options.max_cleanup_passes; ++pass) {
    std::vector<int> offending;
    for (int r = 0; r < static_cast<int>(regions.list.size()); ++r)
      if (too_small(regions.list[r])) offending.push_back(r);
    std::vector<char> dissolve_face(nf, 0);
    for (int r : offending)
      for (int f = 0; f < nf; ++f)
        if (regions.of_face[f] == r) dissolve_face[f] = 1;
    int thin_faces = 0;
    if (offending.empty() && options.open_thin_parts) {
      thin_faces =
          mark_thin_parts(mesh, adjacency, regions.of_face, centroid_mm, options.mm_per_unit,
                          options.min_region_width_mm, &dissolve_face);
    }
    if (offending.empty() && thin_faces == 0) break;
    // Dissolve them: their faces take the filament of the surrounding regions, growing in
    // from the border one ring at a time (a sliver across two colours splits between them).
    // A dissolved face never takes back the filament it had.
    const std::vector<int> before = label;
    for (int f = 0; f < nf; ++f)
      if (dissolve_face[f]) label[f] = -1;
    out.regions_merged += static_cast<int>(offending.size());
    out.thin_faces_reassigned += thin_faces;
    for (;;) {
      std::vector<std::pair<int, int>> ring;  // (face, new filament)
      for (int f = 0; f < nf; ++f) {
        if (label[f] >= 0) continue;
        std::fill(votes.begin(), votes.end(), 0);
        for (int g : adjacency.row(f))
          if (g >= 0 && label[g] >= 0 && label[g] != before[f]) ++votes[label[g]];
        const int top = *std::max_element(votes.begin(), votes.end());
        if (top == 0) continue;
        int best = -1;
        double best_d = 1e300;
        for (int c = 0; c < k; ++c)
          if (votes[c] == top && (out.face_lab[f] - palette[c]).squaredNorm() < best_d) {
            best_d = (out.face_lab[f] - palette[c]).squaredNorm();
            best = c;
          }
        ring.push_back({f, best});
      }
      if (ring.empty()) break;
      for (const auto& [f, c] : ring) label[f] = c;
    }
    bool changed = false;
    for (int f = 0; f < nf; ++f) {  // a component made only of offending regions keeps them
      if (label[f] < 0) label[f] = before[f];
      changed = changed || label[f] != before[f];
    }
    if (!changed) break;
    regions = find_regions(mesh, adjacency, label, area_mm2, options.mm_per_unit);
  }

  for (int f = 0; f < nf; ++f) {
    FilamentRegion& r = regions.list[regions.of_face[f]];
    r.mean_lab += out.face_lab[f] * area_mm2[f];
  }
  for (FilamentRegion& r : regions.list) {
    if (r.area_mm2 > 0) r.mean_lab /= r.area_mm2;
    r.delta_e = delta_e76(r.mean_lab, palette[r.filament]);
  }
  out.face_filament = std::move(label);
  out.face_region = std::move(regions.of_face);
  out.regions = std::move(regions.list);
  return out;
}

}  // namespace cs
