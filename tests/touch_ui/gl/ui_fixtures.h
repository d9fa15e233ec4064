// Fixed inputs for the touch UI's tests, golden screenshots and benchmark: the pig example's
// drawing and annotations, a generated viewfinder frame, a generated part mesh and a generated
// textured model (an ellipsoid with the drawing projected on it, as texturing would).
#pragma once

#include <filesystem>

#include <opencv2/core/mat.hpp>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/io/annotations.h"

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

}  // namespace cs::touch_ui::testing
