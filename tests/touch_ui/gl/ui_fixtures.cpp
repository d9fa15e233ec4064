#include "ui_fixtures.h"

#include <cmath>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/print/filament_preview.h"
#include "pipeline/print/mmu_painting.h"
#include "render/gles_mesh_renderer.h"
#include "tests/pipeline/print/generated_toy.h"

namespace cs::touch_ui::testing {

std::filesystem::path pig_drawing_path() {
  return std::filesystem::path(CS_SOURCE_DIR) / "examples/pig/drawing.png";
}
std::filesystem::path pig_annotations_path() {
  return std::filesystem::path(CS_SOURCE_DIR) / "examples/pig/annotations.json";
}
cv::Mat pig_drawing() { return cv::imread(pig_drawing_path().string(), cv::IMREAD_COLOR); }
Annotations pig_annotations() {
  AnnotationLoadResult r = load_annotations(pig_annotations_path());
  return r.ok() ? *r.annotations : Annotations{};
}

cv::Mat viewfinder_frame() {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(92, 110, 128));  // a wooden-ish table
  for (int y = 0; y < frame.rows; y += 40) {
    cv::line(frame, {0, y}, {frame.cols, y + 20}, cv::Scalar(80, 98, 116), 3);
  }
  const cv::Mat drawing = pig_drawing();
  const cv::Point2f from[4] = {{0, 0},
                               {static_cast<float>(drawing.cols), 0},
                               {static_cast<float>(drawing.cols), static_cast<float>(drawing.rows)},
                               {0, static_cast<float>(drawing.rows)}};
  const cv::Point2f to[4] = {{110, 90}, {540, 70}, {575, 400}, {80, 385}};
  const cv::Mat h = cv::getPerspectiveTransform(from, to);
  cv::warpPerspective(drawing, frame, h, frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  return frame;
}

TriMesh ellipsoid(double cx, double cy, double rx, double ry, double rz, int rings, int segments) {
  TriMesh m;
  const int nv = 2 + (rings - 1) * segments;
  m.V.resize(nv, 3);
  m.V.row(0) << cx, cy + ry, 0;
  m.V.row(nv - 1) << cx, cy - ry, 0;
  for (int r = 1; r < rings; ++r) {
    const double phi = std::numbers::pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double theta = 2 * std::numbers::pi * s / segments;
      m.V.row(1 + (r - 1) * segments + s) << cx + rx * std::sin(phi) * std::cos(theta),
          cy + ry * std::cos(phi), rz * std::sin(phi) * std::sin(theta);
    }
  }
  std::vector<Eigen::Vector3i> faces;
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    faces.emplace_back(0, at(1, s + 1), at(1, s));
    faces.emplace_back(nv - 1, at(rings - 1, s), at(rings - 1, s + 1));
  }
  for (int r = 1; r < rings - 1; ++r) {
    for (int s = 0; s < segments; ++s) {
      faces.emplace_back(at(r, s), at(r, s + 1), at(r + 1, s + 1));
      faces.emplace_back(at(r, s), at(r + 1, s + 1), at(r + 1, s));
    }
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = faces[i];
  return m;
}

TexturedMesh textured_pig_blob() {
  const cv::Mat drawing = pig_drawing();
  const double w = drawing.cols, h = drawing.rows;
  TexturedMesh t;
  // Drawing frame: Y = H - v. The pig's body sits around (250, 190) in the image.
  t.mesh = ellipsoid(270, h - 180, 230, 120, 90);
  t.uv.resize(t.mesh.V.rows(), 2);
  for (Eigen::Index i = 0; i < t.mesh.V.rows(); ++i) {
    t.uv(i, 0) = t.mesh.V(i, 0) / w;  // the drawing's own projection
    t.uv(i, 1) = t.mesh.V(i, 1) / h;
  }
  t.face_uv = t.mesh.F;
  t.texture = drawing;
  return t;
}

FilamentToyPreview filament_toy_preview(int panel_px) {
  FilamentToyPreview out;
  out.toy = cs::testing::make_toy_cube(8, 64);
  const std::vector<Filament> filaments = cs::testing::toy_filaments();
  FilamentQuantisationOptions q;
  q.mm_per_unit = 20.0 / (2 * cs::testing::kToyHalf);  // printed 20 mm high
  const FilamentQuantisation quantised = quantise_to_filaments(out.toy, filaments, q);
  if (!quantised.error.empty()) return out.error = quantised.error, out;
  MmuPaintingOptions p;
  p.mm_per_unit = q.mm_per_unit;
  const MmuPainting painting = paint_filaments(out.toy, filaments, quantised, p);
  render::register_mesh_renderers();
  FilamentPreviewOptions options;
  options.panel_px = panel_px;
  options.background = filament_preview_background(filaments);
  const PipelineExpected<FilamentPreviewImage> r =
      render_filament_preview("egl", out.toy, painting, filaments, options);
  if (!r.has_value()) return out.error = r.error().message, out;
  out.image = r->image;
  out.panel_px = panel_px;
  out.panel_top = r->panel_top;
  out.background = options.background;
  std::vector<bool> used(filaments.size(), false);
  for (const FilamentRegion& region : quantised.regions) used[region.filament] = true;
  for (std::size_t k = 0; k < filaments.size(); ++k)
    if (used[k]) out.used.push_back(filaments[k]);
  return out;
}

}  // namespace cs::touch_ui::testing
