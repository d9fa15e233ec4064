// A triangle mesh with one texture atlas: what texturing produces and what the exporters, the
// preview and inpainting take.
#pragma once

#include "pipeline/core/mesh.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace cs {

struct TexturedMesh {
  TriMesh mesh;  // #V x 3 positions; the drawing frame in pixels unless a function says otherwise
  // #UV x 2 texture coordinates in [0,1]^2, OpenGL/OBJ convention: (0,0) is the bottom-left
  // corner of `texture`, (1,1) its top-right; texel (col, row) has its centre at
  // ((col + 0.5) / width, 1 - (row + 0.5) / height).
  Eigen::MatrixX2d uv;
  Eigen::MatrixX3i face_uv;  // #F x 3: rows of `uv` per face corner (UV seams split here only)
  cv::Mat texture;           // CV_8UC3, BGR (OpenCV's order), row 0 at the top (v = 1)
  // #F, or empty: 1 where the texture is unknown (not seen in the drawing, nor its mirror image)
  // and inpainting must fill it.
  std::vector<std::uint8_t> ill_textured;

  int num_faces() const { return static_cast<int>(mesh.F.rows()); }
};

// Calls fn(x, y, face, b1, b2) for every texel of `mesh.texture` whose centre (x + 0.5, y + 0.5)
// lies inside the uv triangle of one of `faces` (b1, b2: the weights of its corners 1 and 2).
void for_each_texel(const TexturedMesh& mesh, const std::vector<int>& faces,
                    const std::function<void(int, int, int, float, float)>& fn);

}  // namespace cs
