// The "egl" voter's face-map atlas (pass 2's target geometry, disc_voting_egl_internal.h).
#include "render/internal/disc_voting_egl.h"

#include "pipeline/texture/texel_raster.h"

#include <algorithm>
#include <cstddef>

namespace cs::render::egl_voting {

float distance_to_origin(const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                         const Eigen::Vector2f& c) {
  auto cross = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q) {
    return p.x() * q.y() - p.y() * q.x();
  };
  const float s0 = cross(b - a, -a), s1 = cross(c - b, -b), s2 = cross(a - c, -c);
  if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return 0;
  auto segment = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q) {
    const Eigen::Vector2f d = q - p;
    const float len2 = d.squaredNorm();
    const float t = len2 > 0 ? std::clamp(-p.dot(d) / len2, 0.0f, 1.0f) : 0.0f;
    return (p + t * d).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

namespace {

// A target face within the radius: its roi texel corners, the texels whose centres its triangle
// may hold, and its record.
struct Face {
  Eigen::Vector2f t[3];
  cv::Rect box;
  int record = 0;
};

// The target faces of `dst` within the radius, appended to `faces`, their records (GPC and roi
// texel of corner 0, then the GPC's derivatives along +x, +y) to `records`.
void collect_faces(const VotingProblem& problem, const GeodesicDisc& dst, float radius,
                   std::vector<Face>& faces, std::vector<float>& records) {
  const TexturedMesh& mesh = *problem.mesh;
  const std::vector<std::uint8_t>& target_faces = *problem.target_faces;
  const int W = problem.lab.cols, H = problem.lab.rows;
  const cv::Rect roi = problem.roi;
  const Eigen::Vector2f roi_origin(static_cast<float>(roi.x), static_cast<float>(roi.y));
  for (size_t fi = 0; fi < dst.faces.size(); ++fi) {
    const int face = dst.face_ids[fi];
    if (face < 0 || static_cast<size_t>(face) >= target_faces.size() || !target_faces[face])
      continue;
    const Eigen::Vector3i& f = dst.faces[fi];
    const Eigen::Vector2f x0 = dst.coords[f[0]], x1 = dst.coords[f[1]], x2 = dst.coords[f[2]];
    if (distance_to_origin(x0, x1, x2) > radius * 1.001f) continue;
    Face out;
    for (int k = 0; k < 3; ++k) out.t[k] = texel_of(mesh, mesh.face_uv(face, k), W, H) - roi_origin;
    const Eigen::Vector2f &t0 = out.t[0], &t1 = out.t[1], &t2 = out.t[2];
    const TexelBounds bounds = texel_bounds(t0, t1, t2, 0, 0, roi.width, roi.height);
    if (bounds.empty()) continue;
    const float det = texel_triangle_det(t0, t1, t2);
    out.box = cv::Rect(bounds.x0, bounds.y0, bounds.x1 - bounds.x0 + 1, bounds.y1 - bounds.y0 + 1);
    const Eigen::Vector2f dx =
        ((x1 - x0) * (t2.y() - t0.y()) - (x2 - x0) * (t1.y() - t0.y())) / det;
    const Eigen::Vector2f dy =
        ((x2 - x0) * (t1.x() - t0.x()) - (x1 - x0) * (t2.x() - t0.x())) / det;
    out.record = static_cast<int>(records.size() / 8);
    records.insert(records.end(), {x0.x(), x0.y(), t0.x(), t0.y(), dx.x(), dx.y(), dy.x(), dy.y()});
    faces.push_back(out);
  }
}

// Clusters of faces [first, last): face boxes joined while they overlap (faces in far-apart
// charts stay apart), appended to `clusters`.
void cluster_faces(const std::vector<Face>& faces, size_t first, size_t last,
                   std::vector<cv::Rect>& clusters) {
  const size_t own = clusters.size();
  for (size_t i = first; i < last; ++i) {
    cv::Rect box = faces[i].box;
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t c = own; c < clusters.size(); ++c) {
        if ((clusters[c] & box).area() == 0) continue;
        box |= clusters[c];
        clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(c));
        merged = true;
        break;
      }
    }
    clusters.push_back(box);
  }
}

// Each face writes the texel centres inside its triangle (the CPU's inclusive test) into its
// cluster's map (one of the disc's rectangles `rects`); on an edge two faces share, the later one.
void draw_face_map(const std::vector<Face>& faces, size_t first, size_t last,
                   const TargetRect* rects, std::uint32_t count, FaceMapImage& image) {
  for (size_t i = first; i < last; ++i) {
    const Face& f = faces[i];
    const TargetRect* rect = nullptr;
    for (std::uint32_t c = 0; c < count && !rect; ++c) {
      const TargetRect& r = rects[c];
      if ((cv::Rect(r.roi[0], r.roi[1], r.roi[2], r.roi[3]) & f.box) == f.box) rect = &r;
    }
    if (!rect) continue;  // not reached: every box lies in its cluster
    const TexelBounds box{f.box.x, f.box.y, f.box.x + f.box.width - 1, f.box.y + f.box.height - 1};
    rasterise_texels(f.t[0], f.t[1], f.t[2], box, [&](int x, int y, float, float, float) {
      const size_t mx = static_cast<size_t>(rect->map[0] + x - rect->roi[0]),
                   my = static_cast<size_t>(rect->map[1] + y - rect->roi[1]);
      image.map[my * static_cast<size_t>(image.width) + mx] = f.record;
    });
  }
}

}  // namespace

void FaceMapAtlas::clear() {
  target_range_.clear();
  target_discs_.clear();
  rect_data_.clear();
  uploaded_ = false;
}

bool FaceMapAtlas::add(const VotingProblem& problem, float radius, int max_texture_size,
                       FaceMapImage& image, std::string& why) {
  bool grew = false;
  for (const VoteDisc& vd : problem.discs) {
    if (target_range_.count(vd.target)) continue;
    grew = true;
    target_range_.emplace(vd.target, TargetRange{static_cast<int>(target_discs_.size()), 0, 0});
    target_discs_.push_back(vd.target);
  }
  if (!grew) return true;
  uploaded_ = false;
  rect_data_.clear();
  image.width = std::min(4096, max_texture_size);
  std::vector<Face> faces;
  std::vector<cv::Rect> clusters;
  std::vector<std::pair<size_t, size_t>> disc_faces(target_discs_.size());  // range in faces
  std::vector<std::pair<size_t, size_t>> disc_clusters(target_discs_.size());
  int shelf_x = 0, shelf_y = 0, shelf_h = 0;
  for (size_t slot = 0; slot < target_discs_.size(); ++slot) {
    disc_faces[slot].first = faces.size();
    collect_faces(problem, *target_discs_[slot], radius, faces, image.records);
    disc_faces[slot].second = faces.size();
    disc_clusters[slot].first = clusters.size();
    cluster_faces(faces, disc_faces[slot].first, disc_faces[slot].second, clusters);
    disc_clusters[slot].second = clusters.size();
    // The disc's rectangles, their maps packed in shelves.
    TargetRange& range = target_range_.at(target_discs_[slot]);
    range.first = static_cast<std::uint32_t>(rect_data_.size());
    for (size_t c = disc_clusters[slot].first; c < disc_clusters[slot].second; ++c) {
      const cv::Rect& r = clusters[c];
      if (r.width > image.width) {
        why = "a target disc wider than the face map";
        return false;
      }
      if (shelf_x + r.width > image.width) {
        shelf_y += shelf_h;
        shelf_x = 0;
        shelf_h = 0;
      }
      rect_data_.push_back(
          {{r.x, r.y, r.width, r.height}, {shelf_x, shelf_y}, static_cast<std::int32_t>(slot)});
      shelf_x += r.width;
      shelf_h = std::max(shelf_h, r.height);
    }
    range.count = static_cast<std::uint32_t>(rect_data_.size()) - range.first;
  }
  image.height = std::max(1, shelf_y + shelf_h);
  if (image.height > max_texture_size) {
    why = "the target discs' face map is too large";
    return false;
  }
  image.map.assign(static_cast<size_t>(image.width) * static_cast<size_t>(image.height), -1);
  for (size_t slot = 0; slot < target_discs_.size(); ++slot) {
    const TargetRange& range = target_range_.at(target_discs_[slot]);
    draw_face_map(faces, disc_faces[slot].first, disc_faces[slot].second,
                  rect_data_.data() + range.first, range.count, image);
  }
  return true;
}

}  // namespace cs::render::egl_voting
