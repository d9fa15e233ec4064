// Build-volume check (docs/printing.md, "Build volume"): the printed model's size in the
// printer's frame against the printer's build volume, and the print height that makes it fit.
//
// In: creature.3mf (millimetres, the print frame of pipeline/export/print_transform.h: z up
// from the plate, its z extent = the requested print height) and the volume (X, Y, Z mm, from
// the printer's printer-volume-supported or printer.build_volume_mm). Out: the model's extent
// and the largest print height, at most the requested one, that fits, or a refusal.
#pragma once

#include <array>
#include <optional>
#include <string>

namespace cs::kiosk {

struct ModelExtent {
  std::array<double, 3> size_mm{0, 0, 0};  // x, y, z extent of every vertex of every mesh
};

// Reads the 3MF with lib3mf; nullopt (and `error`) for a file it cannot read or with no
// vertices. Never throws.
std::optional<ModelExtent> read_model_extent(const std::string& model_3mf, std::string* error);

struct PrintFit {
  bool fits = false;         // `height_mm` fits the volume and is at least the minimum
  double height_mm = 0;      // the print height to build (= requested when it already fits)
  bool scaled = false;       // height_mm < requested
  std::string staff_reason;  // set when !fits: what does not fit, in mm
};

// The model scales uniformly with the print height, so the largest height that fits is
// requested * min(1, X / x, Y / y, Z / z), rounded down to 0.1 mm. A volume with a zero
// dimension is unknown: everything fits.
PrintFit fit_print_height(const ModelExtent& extent, double requested_height_mm,
                          const std::array<double, 3>& volume_mm, double min_height_mm);

}  // namespace cs::kiosk
