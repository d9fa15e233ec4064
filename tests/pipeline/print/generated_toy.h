// A generated textured toy for the filament tests and benchmarks: a cube (drawing frame,
// pixels, centre (150, 150, 0), side 200) with N x N cells per side, every side its own
// texture tile, coloured by a function of the surface point with known regions:
//   red above Y_rel = 13.7, blue below; on the front (+Z) a green disc (centre (-30, -40),
//   radius 30) and a yellow dot (centre (50, 50), radius 4: under the printable minimum); on
//   the right (+X) a yellow stripe one cell wide (sliver); on the back (-Z) a yellow square
//   of 60 x 60 (stays); on the top (+Y) a yellow 40 x 40 blob (stays) with a tail one cell
//   wide and 35 long (a thin part of a region that is printable as a whole).
#pragma once

#include <array>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/print/filament_quantisation.h"

namespace cs::testing {

constexpr double kToyHalf = 100, kToyCentre = 150;
TexturedMesh make_toy_cube(int cells_per_side, int tile_texels = 256);
// Texture colour (R, G, B) at a surface point, relative to the centre; `printable_only`
// leaves out the dot and the stripe.
std::array<std::uint8_t, 3> toy_colour(const Eigen::Vector3d& rel, bool printable_only = false);
// red, blue, green, yellow, white
std::vector<Filament> toy_filaments();

}  // namespace cs::testing
