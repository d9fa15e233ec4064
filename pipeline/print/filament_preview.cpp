#include "pipeline/print/filament_preview.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <utility>

namespace cs {
namespace {

constexpr int kPaletteBlock = 8;  // texels per filament block: flat under linear filtering
constexpr int kSwatchHeight = 40;
constexpr int kLabelHeight = 30;

}  // namespace

FilamentColouredMesh filament_coloured_mesh(const TexturedMesh& mesh, const MmuPainting& painting,
                                            const std::vector<Filament>& filaments) {
  FilamentColouredMesh out;
  const int nf = mesh.num_faces();
  const int k = static_cast<int>(filaments.size());
  if (k == 0 || static_cast<int>(painting.face_code.size()) != nf) return out;
  out.mesh.texture = cv::Mat(kPaletteBlock, kPaletteBlock * k, CV_8UC3);
  out.mesh.uv.resize(k, 2);
  for (int i = 0; i < k; ++i) {
    const auto& rgb = filaments[i].srgb;
    out.mesh.texture.colRange(i * kPaletteBlock, (i + 1) * kPaletteBlock)
        .setTo(cv::Scalar(rgb[2], rgb[1], rgb[0]));
    out.mesh.uv.row(i) << (i + 0.5) / k, 0.5;
  }
  // A corner is a combination of mesh vertices with dyadic weights (midpoint splits), exact
  // in double: the same key on both faces of an edge.
  using Key = std::vector<std::pair<int, double>>;
  std::map<Key, int> corner_index;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> faces, face_uv;
  std::vector<PaintedPart> parts;
  for (int f = 0; f < nf; ++f) {
    parts.clear();
    if (!decode_mmu_segmentation(painting.face_code[f], &parts)) {
      ++out.undecodable;
      continue;
    }
    for (const PaintedPart& part : parts) {
      Eigen::Vector3i tri;
      for (int c = 0; c < 3; ++c) {
        Key key;
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int i = 0; i < 3; ++i) {
          const double w = part.barycentric(c, i);
          if (w == 0) continue;
          key.emplace_back(mesh.mesh.F(f, i), w);
          p += w * mesh.mesh.V.row(mesh.mesh.F(f, i)).transpose();
        }
        std::sort(key.begin(), key.end());
        auto [it, added] =
            corner_index.try_emplace(std::move(key), static_cast<int>(positions.size()));
        if (added) positions.push_back(p);
        tri[c] = it->second;
      }
      const int filament = std::clamp(part.state - 1, 0, k - 1);  // state 0: the object's T0
      faces.push_back(tri);
      face_uv.push_back(Eigen::Vector3i::Constant(filament));
      out.face_filament.push_back(filament);
    }
  }
  out.mesh.mesh.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t i = 0; i < positions.size(); ++i) out.mesh.mesh.V.row(i) = positions[i];
  out.mesh.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  out.mesh.face_uv.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    out.mesh.mesh.F.row(i) = faces[i];
    out.mesh.face_uv.row(i) = face_uv[i];
  }
  return out;
}

cv::Scalar filament_preview_background(const std::vector<Filament>& filaments) {
  static const std::array<std::uint8_t, 3> kCandidates[] = {
      {206, 222, 240},  // pale sky blue
      {232, 222, 200},  // warm sand
      {150, 156, 166},  // mid grey
      {212, 236, 214},  // pale mint
  };
  auto lab = [](const std::array<std::uint8_t, 3>& c) {
    cv::Mat3f px(1, 1, cv::Vec3f(c[2] / 255.f, c[1] / 255.f, c[0] / 255.f)), out;
    cv::cvtColor(px, out, cv::COLOR_BGR2Lab);
    return out(0, 0);
  };
  std::array<std::uint8_t, 3> best = kCandidates[0];
  double best_distance = -1;
  for (const auto& candidate : kCandidates) {
    double nearest = 1e9;
    for (const Filament& f : filaments)
      nearest = std::min(nearest, cv::norm(lab(candidate) - lab(f.srgb)));
    if (nearest > best_distance) best_distance = nearest, best = candidate;
  }
  return cv::Scalar(best[2], best[1], best[0]);
}

PipelineExpected<FilamentPreviewImage> render_filament_preview(
    MeshRenderer& renderer, const TexturedMesh& mesh, const MmuPainting& painting,
    const std::vector<Filament>& filaments, const FilamentPreviewOptions& options) {
  const auto invalid = [](std::string why) {
    return pipeline_error(PipelineErrc::kInvalidInput, "filament preview: " + why);
  };
  const int s = options.panel_px;
  if (s < 16 || s > 8192) return invalid("panel size out of range");
  if (filaments.empty()) return invalid("no filaments");
  if (std::string e = check_renderable(mesh); !e.empty()) return invalid(e);
  if (static_cast<int>(painting.face_code.size()) != mesh.num_faces())
    return invalid("the painting does not match the mesh");
  const FilamentColouredMesh coloured = filament_coloured_mesh(mesh, painting, filaments);
  if (coloured.undecodable > 0 || coloured.mesh.num_faces() == 0)
    return invalid(std::to_string(coloured.undecodable) + " faces have a malformed painting code");
  const auto render_failed = [](const PipelineError& error) {
    return pipeline_error(error.code, "filament preview: " + error.message);
  };

  FilamentPreviewImage result;
  OrbitViewOptions orbit;
  orbit.yaw_degrees = options.yaw_deg;
  orbit.pitch_degrees = options.pitch_deg;
  result.camera = orbit_camera(mesh.mesh, cv::Size(s, s), orbit);
  MeshRenderOptions render;
  render.shading = MeshShading::kHeadlight;
  render.ambient = options.ambient;
  render.background = options.background;
  const PipelineExpected<MeshRender> full = renderer.render(mesh, result.camera, render);
  if (!full) return render_failed(full.error());
  const PipelineExpected<MeshRender> painted =
      renderer.render(coloured.mesh, result.camera, render);
  if (!painted) return render_failed(painted.error());

  const int top = kLabelHeight, bottom = kLabelHeight + s;
  cv::Mat image(bottom + kSwatchHeight, 2 * s, CV_8UC3, options.background);
  cv::cvtColor(full->image, image(cv::Rect(0, top, s, s)), cv::COLOR_BGRA2BGR);
  cv::cvtColor(painted->image, image(cv::Rect(s, top, s, s)), cv::COLOR_BGRA2BGR);
  cv::putText(image, "full colour", {10, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {60, 60, 60}, 1,
              cv::LINE_AA);
  cv::putText(image, "filaments", {s + 10, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {60, 60, 60}, 1,
              cv::LINE_AA);
  cv::line(image, {s, 0}, {s, bottom}, {200, 200, 200});
  const int w = 2 * s / static_cast<int>(filaments.size());
  for (std::size_t k = 0; k < filaments.size(); ++k) {
    const auto& rgb = filaments[k].srgb;
    const cv::Rect r(static_cast<int>(k) * w + 4, bottom + 4, w - 8, kSwatchHeight - 8);
    cv::rectangle(image, r, cv::Scalar(rgb[2], rgb[1], rgb[0]), cv::FILLED);
    const double luma = 0.3 * rgb[0] + 0.59 * rgb[1] + 0.11 * rgb[2];
    cv::putText(image, "T" + std::to_string(k) + " " + filaments[k].name, {r.x + 6, r.y + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.5,
                luma > 128 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  result.image = image;
  result.panel_top = top;
  return result;
}

PipelineExpected<FilamentPreviewImage> render_filament_preview(
    std::string_view backend, const TexturedMesh& mesh, const MmuPainting& painting,
    const std::vector<Filament>& filaments, const FilamentPreviewOptions& options) {
  PipelineExpected<std::unique_ptr<MeshRenderer>> created = create_mesh_renderer(backend);
  if (!created) {
    return pipeline_error(created.error().code, "filament preview: " + created.error().message);
  }
  return render_filament_preview(**created, mesh, painting, filaments, options);
}

}  // namespace cs
