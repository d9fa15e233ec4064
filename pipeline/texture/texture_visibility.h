// Paper 5.3: visibility of facets in texture space.
//
// In: any triangle mesh (drawing frame, pixels; several parts may be concatenated) and per-vertex
// texture coordinates into the drawing (#V x 2, drawing frame XY, pixels), and the drawing's size.
// Every face is rasterised into the drawing's pixel grid by its texture coordinates; each texel
// (drawing pixel) is owned by the face nearest the viewer there: the largest Z, interpolated
// linearly over the face with the texel centre's barycentric coordinates in texture space. A texel
// referenced by several faces is seen on one of them only; the others are occluded.
//
// Texel (col, row) is drawing pixel (col, row): its centre is image point (col + 0.5, row + 0.5),
// drawing frame (col + 0.5, H - row - 0.5). A face covers the texels whose centres lie in its
// closed texture-space triangle; equal Z (a shared edge) goes to the lower face index. Faces with
// invalid indices or non-finite coordinates cover nothing and are not visible.
//
// Rule for a visible face:
//  - a face whose texture-space triangle is clockwise or degenerate (signed area <= 0: turned away
//    from the viewer under projection, or folded over by the map) is never visible, though it
//    still takes part in the depth test;
//  - a face that covers texels is visible when it owns at least min_owned_fraction of them;
//  - a face that covers no texel centre (thinner or smaller than a texel) is visible when the
//    texel under its texture-space centroid is unowned, or the face's Z at its centroid is within
//    depth_tolerance of the owner's Z at that point (the owner's plane extended there).
#pragma once

#include "pipeline/core/mesh.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace cs {

struct TexelVisibilityOptions {
  double min_owned_fraction = 0.5;
  // Pixels of drawing-frame Z. On a curved surface the owner's plane, extended to a sliver's
  // centroid, passes a little in front of it; separate layers (a part behind another) are
  // further apart than this.
  double depth_tolerance = 0.5;
};

struct TexelVisibility {
  cv::Mat owner;                      // CV_32S, H x W: face index owning the texel, -1 none
  cv::Mat depth;                      // CV_64F, H x W: the owner's Z there (-inf where none)
  std::vector<int> covered_texels;    // #F
  std::vector<int> owned_texels;      // #F
  std::vector<std::uint8_t> visible;  // #F
};

TexelVisibility texel_visibility(const TriMesh& mesh, const Eigen::MatrixX2d& coords, int width,
                                 int height, const TexelVisibilityOptions& options = {});

}  // namespace cs
