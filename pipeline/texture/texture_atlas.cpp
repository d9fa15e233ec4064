#include "pipeline/texture/texture_atlas.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace cs {
namespace {

struct Layout {
  TextureAtlasLayout layout;
  int width = 0, height = 0;
};

Layout plan_layout(const cv::Rect& crop, double wanted_area, int max_edge) {
  Layout out;
  const double cw = crop.width, ch = crop.height, edge = max_edge;
  const double s_below = edge / std::max(cw, ch + wanted_area / cw);
  const double s_right = edge / std::max(cw + wanted_area / ch, ch);
  bool below = s_below >= s_right;
  double s = std::max(s_below, s_right);
  if (s >= 1) {
    s = 1;
  } else if (std::max(cw, ch) <= edge) {
    // The crop fits at one texel per pixel: keep that, the reserve takes the room left.
    s = 1;
    below = cw * (edge - ch) >= ch * (edge - cw);
  }
  const int crop_w = std::clamp(static_cast<int>(std::floor(cw * s + 1e-9)), 1, max_edge);
  const int crop_h = std::clamp(static_cast<int>(std::floor(ch * s + 1e-9)), 1, max_edge);
  const double wanted = wanted_area * s * s;
  int reserve_w = 0, reserve_h = 0;
  if (wanted > 0) {
    if (below) {
      reserve_w = crop_w;
      reserve_h = std::min(static_cast<int>(std::ceil(wanted / crop_w)), max_edge - crop_h);
    } else {
      reserve_h = crop_h;
      reserve_w = std::min(static_cast<int>(std::ceil(wanted / crop_h)), max_edge - crop_w);
    }
    reserve_w = std::max(reserve_w, 0);
    reserve_h = std::max(reserve_h, 0);
  }
  auto& l = out.layout;
  l.crop = crop;
  l.crop_in_atlas = cv::Rect(0, 0, crop_w, crop_h);
  if (reserve_w > 0 && reserve_h > 0)
    l.reserved = below ? cv::Rect(0, crop_h, reserve_w, reserve_h)
                       : cv::Rect(crop_w, 0, reserve_w, reserve_h);
  l.scale_x = crop_w / cw;
  l.scale_y = crop_h / ch;
  l.density = std::min(l.scale_x, l.scale_y);
  l.reserve_shortfall_texels = std::max(0.0, wanted - static_cast<double>(l.reserved.area()));
  out.width = below ? crop_w : crop_w + l.reserved.width;
  out.height = below ? crop_h + l.reserved.height : crop_h;
  return out;
}

}  // namespace

Eigen::Vector2d atlas_uv(const TextureAtlasLayout& layout, int width, int height,
                         const Eigen::Vector2d& drawing_xy) {
  const cv::Rect& c = layout.crop;
  const double u = std::clamp(drawing_xy.x(), double(c.x), double(c.x + c.width));
  const double v =
      std::clamp(layout.drawing_height - drawing_xy.y(), double(c.y), double(c.y + c.height));
  const double col = (u - c.x) * layout.scale_x + layout.crop_in_atlas.x;
  const double row = (v - c.y) * layout.scale_y + layout.crop_in_atlas.y;
  return {col / width, 1.0 - row / height};
}

TextureAtlas pack_texture_atlas_corners(const TriMesh& mesh, const Eigen::MatrixX2d& corner_coords,
                                        const std::vector<std::uint8_t>& ill_textured,
                                        const cv::Mat& drawing,
                                        const TextureAtlasOptions& options) {
  TextureAtlas out;
  const int num_faces = static_cast<int>(mesh.F.rows());
  if (drawing.empty() || drawing.depth() != CV_8U ||
      (drawing.channels() != 1 && drawing.channels() != 3 && drawing.channels() != 4)) {
    out.error = "texture atlas: the drawing is not an 8-bit gray, BGR or BGRA image";
    return out;
  }
  if (corner_coords.rows() != 3 * num_faces || !corner_coords.allFinite()) {
    out.error = "texture atlas: texture coordinates are not 3 #F x 2 finite values";
    return out;
  }
  if (!ill_textured.empty() && static_cast<int>(ill_textured.size()) != num_faces) {
    out.error = "texture atlas: ill-textured flags are not #F";
    return out;
  }
  if (options.max_edge < 1) {
    out.error = "texture atlas: the largest edge must be at least one texel";
    return out;
  }
  if (num_faces == 0) {
    out.error = "texture atlas: the mesh has no faces";
    return out;
  }
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows()) {
    out.error = "texture atlas: the mesh has faces with invalid vertex indices";
    return out;
  }
  cv::Mat bgr;
  if (drawing.channels() == 1)
    cv::cvtColor(drawing, bgr, cv::COLOR_GRAY2BGR);
  else if (drawing.channels() == 4)
    cv::cvtColor(drawing, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = drawing;
  const double H = bgr.rows;

  // The crop: image-coordinate bounding box of the coordinates, padded, clipped to the drawing.
  const Eigen::Vector2d lo = corner_coords.colwise().minCoeff(),
                        hi = corner_coords.colwise().maxCoeff();
  const int x0 = static_cast<int>(std::floor(lo.x())) - options.padding_px;
  const int x1 = static_cast<int>(std::ceil(hi.x())) + options.padding_px;
  const int y0 = static_cast<int>(std::floor(H - hi.y())) - options.padding_px;
  const int y1 = static_cast<int>(std::ceil(H - lo.y())) + options.padding_px;
  const cv::Rect crop = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (crop.empty()) {
    out.error = "texture atlas: the texture coordinates lie outside the drawing";
    return out;
  }

  double ill_area = 0;
  for (int f = 0; f < num_faces; ++f) {
    if (ill_textured.empty() || !ill_textured[static_cast<size_t>(f)]) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    ill_area += 0.5 * (b - a).cross(c - a).norm();
  }
  Layout plan = plan_layout(crop, options.reserve_factor * ill_area, options.max_edge);
  plan.layout.ill_area_px2 = ill_area;
  plan.layout.drawing_height = bgr.rows;
  out.layout = plan.layout;

  cv::Mat atlas(plan.height, plan.width, CV_8UC3, options.fill_bgr);
  const cv::Mat source = bgr(crop);
  cv::Mat target = atlas(plan.layout.crop_in_atlas);
  if (plan.layout.crop_in_atlas.size() == crop.size())
    source.copyTo(target);
  else
    cv::resize(source, target, plan.layout.crop_in_atlas.size(), 0, 0, cv::INTER_AREA);

  TexturedMesh& t = out.textured;
  t.mesh = mesh;
  t.texture = atlas;
  t.ill_textured = ill_textured.empty()
                       ? std::vector<std::uint8_t>(static_cast<size_t>(num_faces), 0)
                       : ill_textured;
  t.face_uv.resize(num_faces, 3);
  // One uv row per distinct (vertex, coordinates): seams only where corners differ.
  std::map<std::tuple<int, double, double>, int> uv_index;
  std::vector<Eigen::Vector2d> uvs;
  for (int f = 0; f < num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d xy = corner_coords.row(3 * f + k);
      const auto key = std::make_tuple(mesh.F(f, k), xy.x(), xy.y());
      auto [it, inserted] = uv_index.emplace(key, static_cast<int>(uvs.size()));
      if (inserted) uvs.push_back(atlas_uv(out.layout, plan.width, plan.height, xy));
      t.face_uv(f, k) = it->second;
    }
  t.uv.resize(static_cast<int>(uvs.size()), 2);
  for (size_t i = 0; i < uvs.size(); ++i) t.uv.row(static_cast<int>(i)) = uvs[i].transpose();
  return out;
}

TextureAtlas pack_texture_atlas(const TriMesh& mesh, const Eigen::MatrixX2d& vertex_coords,
                                const std::vector<std::uint8_t>& ill_textured,
                                const cv::Mat& drawing, const TextureAtlasOptions& options) {
  if (vertex_coords.rows() != mesh.V.rows() || mesh.F.size() == 0 || mesh.F.minCoeff() < 0 ||
      mesh.F.maxCoeff() >= mesh.V.rows()) {
    TextureAtlas out;
    out.error = "texture atlas: texture coordinates are not #V x 2, or the mesh has invalid faces";
    return out;
  }
  Eigen::MatrixX2d corners(3 * mesh.F.rows(), 2);
  for (int f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) corners.row(3 * f + k) = vertex_coords.row(mesh.F(f, k));
  return pack_texture_atlas_corners(mesh, corners, ill_textured, drawing, options);
}

}  // namespace cs
