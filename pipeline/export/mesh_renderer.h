// Rendering a cs::TexturedMesh into an image, behind an interface so that the pipeline stays
// free of GL. Backends are registered by name; render/ provides "egl" (GLES 3 on EGL, offscreen)
// and registers it with cs::render::register_mesh_renderers().
//
// Camera model. A mesh point p (drawing frame, pixels) goes to the view frame
//   q = rotation * (p - pivot)          (x right, y up, z toward the viewer)
// and lands at the continuous output position (x right, y down; output pixel (c, r) covers
// [c, c+1) x [r, r+1) and is sampled at its centre)
//   x = pivot_pixel.x + scale * q.x / w,   y = pivot_pixel.y - scale * q.y / w,
// with w = 1 (orthographic) or w = (d - q.z) / d for a perspective camera at distance d from the
// pivot (scale then holds at the pivot's depth). Nearer surfaces (larger q.z) hide farther ones.
//
// drawing_view_camera() is the drawing's own view: drawing pixel (u, v) lands exactly on output
// position (s u, s v), so that a render of a mesh textured by the drawing's projection can be
// compared with the drawing pixel by pixel.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/textured_mesh.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cs {

struct MeshCamera {
  cv::Size image_size;                                     // output width x height, pixels
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // drawing frame -> view frame
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();         // drawing frame, pixels
  Eigen::Vector2d pivot_pixel = Eigen::Vector2d::Zero();  // where the pivot lands (x right, y down)
  double scale = 1.0;                                     // output pixels per drawing pixel
  double perspective_distance = 0.0;  // 0: orthographic; else camera-to-pivot distance, pixels
};

// The drawing's own view of a drawing of drawing_size (W x H) pixels: output (s W) x (s H)
// (rounded), drawing pixel (u, v) at output position (s u, s v).
MeshCamera drawing_view_camera(cv::Size drawing_size, double scale = 1.0);

struct OrbitViewOptions {
  double yaw_degrees = 0;    // > 0: the camera moves toward +X and sees more of the +X side
  double pitch_degrees = 0;  // > 0: the camera moves up (+Y) and sees more of the top; |.| < 89
  double margin = 0.06;      // empty border on each side, as a fraction of the image size
  // 0: orthographic; else the camera's distance from the pivot in units of the mesh's
  // bounding-sphere radius (e.g. 4 for a gentle perspective).
  double perspective_distance_radii = 0;
};

// A camera orbiting the centre of the mesh's bounding box, framed so that the whole mesh fits
// image_size with the margin, centred. An empty mesh gives a camera on the origin at scale 1.
MeshCamera orbit_camera(const TriMesh& mesh, cv::Size image_size, const OrbitViewOptions& options);

enum class MeshShading {
  kUnlit,      // the texture as it is (drawing-view comparisons)
  kHeadlight,  // soft diffuse light from just above the camera, two-sided (novel views)
};

struct MeshRenderOptions {
  MeshShading shading = MeshShading::kUnlit;
  double ambient = 0.45;                 // headlight: the light's floor, the rest is diffuse
  cv::Scalar background{255, 255, 255};  // BGR behind the mesh (edges blend into it)
  // Colour of meshes without a texture (or without uv), BGR.
  cv::Scalar untextured_colour{200, 200, 200};
  int samples = 4;  // anti-aliasing samples per pixel (1 = none); capped by the backend
};

struct MeshRender {
  cv::Mat image;  // CV_8UC4 BGRA, image_size; BGR composited on the background, A = coverage
  cv::Mat mask;   // CV_8UC1, 255 where the mesh covers at least half of the pixel, else 0
};

class MeshRenderer {
 public:
  virtual ~MeshRenderer() = default;
  virtual std::string_view backend() const = 0;
  // One result per camera. The mesh goes to the backend once for all of them. Bad input (wrong
  // shapes, indices out of range, non-finite values, empty images) gives results with an error
  // (kInvalidInput); a backend failing while it draws, kRender.
  // A renderer is used by one thread at a time.
  virtual std::vector<PipelineExpected<MeshRender>> render(const TexturedMesh& mesh,
                                                           const std::vector<MeshCamera>& cameras,
                                                           const MeshRenderOptions& options) = 0;
  PipelineExpected<MeshRender> render(const TexturedMesh& mesh, const MeshCamera& camera,
                                      const MeshRenderOptions& options);
};

// What is wrong with the mesh for rendering (shapes, indices, finite values), or "" when nothing.
std::string check_renderable(const TexturedMesh& mesh);

// A backend factory: a renderer, or why there is none (kUnavailable: e.g. "no EGL device").
using MeshRendererFactory = std::function<PipelineExpected<std::unique_ptr<MeshRenderer>>()>;

// Registry of backends by name. A name is registered once: false for an empty name or
// factory, or a name already there (the first stays).
bool register_mesh_renderer(const std::string& name, MeshRendererFactory factory);
std::vector<std::string> mesh_renderers();

// A renderer (never null), or kUnavailable with a message: an unknown name or a failing backend.
// Never throws.
PipelineExpected<std::unique_ptr<MeshRenderer>> create_mesh_renderer(
    std::string_view backend = "egl");

}  // namespace cs
