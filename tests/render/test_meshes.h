// Generated textured meshes and a CPU z-buffer reference for the render tests.
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/export/mesh_renderer.h"

#include <opencv2/core.hpp>

namespace cs::render::testing {

// A rectangle [x0,x1] x [y0,y1] at depth z, facing +Z, uv = the drawing projection
// (X / W, Y / H) of a drawing of drawing_size.
TexturedMesh projected_rectangle(double x0, double y0, double x1, double y1, double z,
                                 cv::Size drawing_size, const cv::Mat& texture);

// A UV sphere (rings x segments), outward CCW, with uv = the drawing projection.
TexturedMesh projected_sphere(const Eigen::Vector3d& centre, double radius, int rings, int segments,
                              cv::Size drawing_size, const cv::Mat& texture);

// The same sphere with a longitude/latitude parametrisation (u = longitude / 2 pi measured from
// +Z toward +X, v = latitude from the south pole), UV seam at the back.
TexturedMesh lat_long_sphere(const Eigen::Vector3d& centre, double radius, int rings, int segments,
                             const cv::Mat& texture);

// An axis-aligned box whose six faces have uniform colours, via a 3 x 2 texel texture:
// +X, -X, +Y, -Y, +Z, -Z.
TexturedMesh coloured_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
extern const cv::Vec3b kBoxFaceColours[6];

// A smooth, colourful test image (gradients plus low-frequency waves), CV_8UC3.
cv::Mat smooth_texture(cv::Size size);
// A drawing-like test image: white paper, filled shapes with dark outlines, CV_8UC3.
cv::Mat drawing_like_texture(cv::Size size);

// A triangulated OBJ with `vt` texture coordinates (v, vt, f v/vt[/vn] only), scaled by `scale`
// about the origin, textured by `texture_png`. Empty mesh and a message in `error` on failure.
TexturedMesh read_textured_obj(const std::string& obj_file, const std::string& texture_png,
                               double scale, std::string& error);

// A creature-like test model in the drawing frame of a drawing of drawing_size: a body and a
// head (spheres), textured by the drawing's projection.
TexturedMesh two_sphere_creature(cv::Size drawing_size, const cv::Mat& drawing);

// CPU reference: unlit, one sample per pixel centre, bilinear texture lookup with GL's
// conventions (clamp to edge, no mipmaps). Returns CV_8UC3 (background white) and `covered`.
cv::Mat reference_render(const TexturedMesh& mesh, const MeshCamera& camera, cv::Mat& covered);

}  // namespace cs::render::testing
