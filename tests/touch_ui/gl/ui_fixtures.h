// Fixed inputs for the touch UI's tests, golden screenshots and benchmark: the pig example's
// drawing and annotations, a generated viewfinder frame, a generated part mesh and a generated
// textured model (an ellipsoid with the drawing projected on it, as texturing would).
#pragma once

#include <filesystem>

#include <opencv2/core/mat.hpp>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/io/annotations.h"
#include "pipeline/print/filament_quantisation.h"

namespace cs::touch_ui::testing {

std::filesystem::path pig_drawing_path();
std::filesystem::path pig_annotations_path();
cv::Mat pig_drawing();          // BGR
Annotations pig_annotations();  // the example file, parsed
// The drawing on a table, seen at an angle, 640 x 480 BGR.
cv::Mat viewfinder_frame();
// A closed ellipsoid in the drawing frame: centre (cx, cy, 0), radii (rx, ry, rz).
TriMesh ellipsoid(double cx, double cy, double rx, double ry, double rz, int rings = 24,
                  int segments = 48);
// The ellipsoid over the pig's body with the drawing projected as its texture.
TexturedMesh textured_pig_blob();

// The filament printing tests' generated toy (tests/pipeline/print/generated_toy.h, a 20 mm
// cube in red, blue, green and yellow) quantised to the five toy filaments, painted and
// rendered by render_filament_preview on the "egl" renderer, as the paint stage does.
struct FilamentToyPreview {
  TexturedMesh toy;
  cv::Mat image;  // BGR, 2 * panel_px wide; the filament panel at (panel_px, panel_top)
  int panel_px = 0, panel_top = 0;
  cv::Scalar background;       // BGR
  std::vector<Filament> used;  // T0 first
  std::string error;           // empty on success
};
FilamentToyPreview filament_toy_preview(int panel_px = 480);

}  // namespace cs::touch_ui::testing
