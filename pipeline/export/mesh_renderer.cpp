#include "pipeline/export/mesh_renderer.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

namespace cs {

MeshCamera drawing_view_camera(cv::Size drawing_size, double scale) {
  MeshCamera camera;
  camera.image_size = cv::Size(static_cast<int>(std::lround(drawing_size.width * scale)),
                               static_cast<int>(std::lround(drawing_size.height * scale)));
  camera.scale = scale;
  // x = s X = s u; y = s H - s Y = s v.
  camera.pivot_pixel = Eigen::Vector2d(0.0, scale * drawing_size.height);
  return camera;
}

MeshCamera orbit_camera(const TriMesh& mesh, cv::Size image_size, const OrbitViewOptions& options) {
  MeshCamera camera;
  camera.image_size = image_size;
  if (mesh.V.rows() == 0 || image_size.width <= 0 || image_size.height <= 0) return camera;

  const double pi = 3.14159265358979323846;
  const double yaw = options.yaw_degrees * pi / 180.0;
  const double pitch = std::clamp(options.pitch_degrees, -89.0, 89.0) * pi / 180.0;
  // Camera direction from the pivot; the view frame's rows are its right, up and back axes.
  const Eigen::Vector3d back(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                             std::cos(yaw) * std::cos(pitch));
  const Eigen::Vector3d right = Eigen::Vector3d::UnitY().cross(back).normalized();
  const Eigen::Vector3d up = back.cross(right);
  camera.rotation.row(0) = right.transpose();
  camera.rotation.row(1) = up.transpose();
  camera.rotation.row(2) = back.transpose();

  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.V.colwise().maxCoeff().transpose();
  camera.pivot = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-9);
  if (options.perspective_distance_radii > 0) {
    camera.perspective_distance = std::max(options.perspective_distance_radii, 1.05) * radius;
  }

  // Extent of the projected vertices at unit scale.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Eigen::Vector3d q = camera.rotation * (mesh.V.row(i).transpose() - camera.pivot);
    const double w = camera.perspective_distance > 0
                         ? (camera.perspective_distance - q.z()) / camera.perspective_distance
                         : 1.0;
    x0 = std::min(x0, q.x() / w);
    x1 = std::max(x1, q.x() / w);
    y0 = std::min(y0, q.y() / w);
    y1 = std::max(y1, q.y() / w);
  }
  const double margin = std::clamp(options.margin, 0.0, 0.45);
  const double usable_w = image_size.width * (1.0 - 2.0 * margin);
  const double usable_h = image_size.height * (1.0 - 2.0 * margin);
  const double extent_x = std::max(x1 - x0, 1e-9), extent_y = std::max(y1 - y0, 1e-9);
  camera.scale = std::min(usable_w / extent_x, usable_h / extent_y);
  camera.pivot_pixel = Eigen::Vector2d(0.5 * image_size.width - camera.scale * 0.5 * (x0 + x1),
                                       0.5 * image_size.height + camera.scale * 0.5 * (y0 + y1));
  return camera;
}

PipelineExpected<MeshRender> MeshRenderer::render(const TexturedMesh& mesh,
                                                  const MeshCamera& camera,
                                                  const MeshRenderOptions& options) {
  std::vector<PipelineExpected<MeshRender>> results =
      render(mesh, std::vector<MeshCamera>{camera}, options);
  if (results.empty())
    return pipeline_error(PipelineErrc::kRender, "the renderer returned nothing");
  return std::move(results.front());
}

std::string check_renderable(const TexturedMesh& textured) {
  const TriMesh& mesh = textured.mesh;
  const Eigen::Index nv = mesh.V.rows();
  if (mesh.F.rows() == 0) return "the mesh has no faces";
  if (!mesh.V.allFinite()) return "the mesh has non-finite vertex positions";
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= nv) {
    return "a face refers to a vertex that does not exist";
  }
  const bool textured_input = !textured.texture.empty();
  if (textured_input) {
    if (textured.texture.type() != CV_8UC3) return "the texture is not CV_8UC3 (BGR)";
    if (textured.face_uv.rows() != mesh.F.rows()) {
      return "face_uv has " + std::to_string(textured.face_uv.rows()) + " rows for " +
             std::to_string(mesh.F.rows()) + " faces";
    }
    if (textured.uv.rows() == 0) return "the mesh has a texture but no uv";
    if (!textured.uv.allFinite()) return "the uv has non-finite values";
    if (textured.face_uv.minCoeff() < 0 || textured.face_uv.maxCoeff() >= textured.uv.rows()) {
      return "face_uv refers to a uv row that does not exist";
    }
  }
  return {};
}

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, MeshRendererFactory, std::less<>> factories;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

bool register_mesh_renderer(const std::string& name, MeshRendererFactory factory) {
  if (name.empty() || !factory) return false;
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  return r.factories.emplace(name, std::move(factory)).second;  // the first stays
}

std::vector<std::string> mesh_renderers() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& entry : r.factories) names.push_back(entry.first);
  return names;
}

PipelineExpected<std::unique_ptr<MeshRenderer>> create_mesh_renderer(std::string_view backend) {
  MeshRendererFactory factory;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.factories.find(backend);
    if (it == r.factories.end()) {
      std::string known;
      for (const auto& entry : r.factories) known += (known.empty() ? "" : ", ") + entry.first;
      return pipeline_error(PipelineErrc::kUnavailable,
                            "no mesh renderer '" + std::string(backend) +
                                "' is registered (known: " +
                                (known.empty() ? "none; link cs_render and call "
                                                 "cs::render::register_mesh_renderers()"
                                               : known) +
                                ")");
    }
    factory = it->second;
  }
  PipelineExpected<std::unique_ptr<MeshRenderer>> renderer = factory();
  if (renderer && *renderer == nullptr)
    return pipeline_error(PipelineErrc::kUnavailable,
                          "the '" + std::string(backend) + "' mesh renderer could not be created");
  return renderer;
}

}  // namespace cs
