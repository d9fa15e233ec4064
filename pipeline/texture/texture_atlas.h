// The texture atlas of textured parts: the drawing's crop that the texture coordinates reach,
// plus free room for the charts inpainting adds for the ill-textured region.
//
// In: a mesh (drawing frame), texture coordinates into the drawing (drawing frame XY, pixels;
// per vertex #V x 2, or per face corner 3F x 2 with row 3 f + k for corner k of face f), the
// ill-textured flags (#F), the drawing (CV_8UC3 BGR, or gray / BGRA, row 0 at the top) and the
// largest atlas edge (--texture-size). Out: a cs::TexturedMesh whose uv sample the same drawing
// colours, and the layout:
//
//   +---------------------------+      The crop (bounding box of the coordinates plus padding,
//   | crop of the drawing       |      clipped to the drawing) at `density` texels per drawing
//   | at `density` texels / px  |      pixel: 1 when it fits, else scaled down (cv::INTER_AREA)
//   +---------------------------+      so that the larger atlas edge is max_edge.
//   | reserved (fill colour)    |      Below it (or to its right, whichever keeps the density
//   +---------------------------+      higher) `reserved`: reserve_factor x the ill-textured 3D
//                                      area x density^2 texels, for inpainting's charts.
// The crop keeps density 1 whenever the crop alone fits: the reserve then shrinks to the room
// left (reserve_shortfall says how much is missing). Ill-textured faces keep UVs into the crop
// (their mirrored drawing coordinates) until inpainting re-charts them into `reserved`.
//
// Mapping: image point (u, v) = (X, H - Y) goes to atlas texel position
// (col, row) = ((u - crop.x) * scale_x + crop_in_atlas.x, (v - crop.y) * scale_y +
// crop_in_atlas.y), and uv = (col / width, 1 - row / height); so drawing pixel (i, j)'s centre
// lands on texel (i - crop.x, j - crop.y)'s centre ((col + 0.5) / width, 1 - (row + 0.5) / height)
// at density 1.
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cs {

struct TextureAtlasOptions {
  int max_edge = 2048;          // the largest atlas edge, texels (--texture-size)
  int padding_px = 2;           // drawing pixels kept around the coordinates (bilinear footprint)
  double reserve_factor = 1.5;  // charts' packing overhead over the ill-textured area
  cv::Scalar fill_bgr{128, 128, 128};  // reserved texels until inpainting writes them
};

struct TextureAtlasLayout {
  cv::Rect crop;           // drawing pixels (image coordinates) held by the atlas
  cv::Rect crop_in_atlas;  // where they are, atlas texels
  cv::Rect reserved;       // free atlas texels for inpainting's charts (empty when none needed)
  double scale_x = 1, scale_y = 1;      // atlas texels per drawing pixel along each axis
  double density = 1;                   // min(scale_x, scale_y): the figure the report states
  double ill_area_px2 = 0;              // 3D area of the ill-textured faces, pixels^2
  double reserve_shortfall_texels = 0;  // wanted minus reserved texels, when the room ran out
  int drawing_height = 0;
};

struct TextureAtlas {
  TexturedMesh textured;
  TextureAtlasLayout layout;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

TextureAtlas pack_texture_atlas(const TriMesh& mesh, const Eigen::MatrixX2d& vertex_coords,
                                const std::vector<std::uint8_t>& ill_textured,
                                const cv::Mat& drawing, const TextureAtlasOptions& options = {});

TextureAtlas pack_texture_atlas_corners(const TriMesh& mesh, const Eigen::MatrixX2d& corner_coords,
                                        const std::vector<std::uint8_t>& ill_textured,
                                        const cv::Mat& drawing,
                                        const TextureAtlasOptions& options = {});

// A drawing-frame point's atlas uv under `layout` (atlas of width x height texels); points off
// the crop are clamped onto it.
Eigen::Vector2d atlas_uv(const TextureAtlasLayout& layout, int width, int height,
                         const Eigen::Vector2d& drawing_xy);

}  // namespace cs
