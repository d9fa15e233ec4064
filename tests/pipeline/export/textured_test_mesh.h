// A generated textured solid for the exporter tests and benchmarks: a closed ellipsoid in the
// UV-sphere layout (poles on the drawing's Y axis), its atlas a lat-long map with a seam at
// u = 0 / 1, and a checker-and-gradient texture so that flipped, mirrored or shifted texture
// coordinates show.
#pragma once

#include "pipeline/core/textured_mesh.h"

namespace cs::testing {

struct EllipsoidSpec {
  int rings = 16;     // latitude bands (>= 2); faces = 2 * segments * (rings - 1)
  int segments = 24;  // longitude bands (>= 3)
  int texture_size = 256;
  Eigen::Vector3d centre{300.0, 400.0, 10.0};  // drawing frame, pixels
  Eigen::Vector3d radii{60.0, 100.0, 40.0};    // along X, Y (height 200 px), Z
};

// Outward CCW faces; #V = 2 + (rings - 1) * segments; #UV = (rings + 1) * (segments + 1).
TexturedMesh textured_ellipsoid(const EllipsoidSpec& spec = {});

}  // namespace cs::testing
