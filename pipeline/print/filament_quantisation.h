// Colour to filaments (issue #7): maps a textured print mesh to the 2-5 filaments loaded in
// the printer, per surface region rather than per texel. Each face takes the filament most of
// its texture samples are nearest to in CIELAB; faces of one filament that touch form a
// region; regions a nozzle cannot print -- smaller than `min_region_area_mm2`, or thinner
// than `min_region_width_mm` (width taken as 2 * area / perimeter, exact for a strip) -- are
// dissolved: their faces take the filament of the surrounding faces, ring by ring from the
// border inwards, and the regions are found again until none is left to dissolve. Then a
// morphological opening on the surface (radius min_region_width_mm / 2) finds the thin
// parts of regions that pass as a whole -- a tail on a blob -- and dissolves those faces.
//
// In:  a TexturedMesh in any length unit, `mm_per_unit` converting it to print millimetres
//      (the print transform's scale s), and the filaments as sRGB.
// Out: one filament index per face, the regions with area, perimeter and the CIE76 Delta E
//      between each region's mean colour and its filament.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/core/textured_mesh.h"

namespace cs {

struct Filament {
  std::string name;
  std::array<std::uint8_t, 3> srgb{};  // R, G, B
};

// sRGB (D65) to CIELAB through OpenCV's conversion: L in [0,100], a and b about [-128,127].
Eigen::Vector3d srgb_to_lab(const std::array<std::uint8_t, 3>& srgb);
double delta_e76(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2);

struct FilamentQuantisationOptions {
  double mm_per_unit = 1.0;
  double min_region_area_mm2 = 4.0;
  double min_region_width_mm = 1.0;  // about two extrusion widths of a 0.4 mm nozzle
  int samples_per_edge = 4;          // texture samples per face: n (n+1) / 2
  bool open_thin_parts = true;       // also remove thin tails of regions that pass as a whole
  int max_cleanup_passes = 64;
};

struct FilamentRegion {
  int filament = 0;
  int faces = 0;
  double area_mm2 = 0;
  double perimeter_mm = 0;            // border with other regions
  Eigen::Vector3d mean_lab{0, 0, 0};  // area-weighted mean of its faces' texture colour
  double delta_e = 0;                 // CIE76 between mean_lab and the filament's colour
};

struct FilamentQuantisation {
  std::vector<int> face_filament;  // #F
  std::vector<int> face_region;    // #F, index into regions
  std::vector<FilamentRegion> regions;
  std::vector<Eigen::Vector3d> face_lab;  // #F mean texture colour of each face
  int regions_before_cleanup = 0;
  int regions_merged = 0;         // regions dissolved into their surroundings
  int thin_faces_reassigned = 0;  // faces of thin parts (opening) given to their neighbours
  std::string error;              // non-empty: bad input, nothing else is filled
};

FilamentQuantisation quantise_to_filaments(const TexturedMesh& mesh,
                                           const std::vector<Filament>& filaments,
                                           const FilamentQuantisationOptions& options = {});

// Texture colour (CIELAB) at barycentric point (b1, b2) of face f (b0 = 1 - b1 - b2).
// `lab_texture` is the texture converted once with lab_texture_of().
cv::Mat lab_texture_of(const cv::Mat& bgr_texture);
Eigen::Vector3d sample_face_lab(const TexturedMesh& mesh, const cv::Mat& lab_texture, int face,
                                double b1, double b2);

}  // namespace cs
