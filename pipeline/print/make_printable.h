// The printable toy (issue #15): the modelled creature made into something a printer makes and
// a child stands on a shelf. After the union and inpainting, before every export.
//
// In: the closed, textured creature in the drawing frame (pixels, Y up, Z toward the viewer),
// the part each face came from and the parts' names and parents. Out: the toy in the printer's
// frame (millimetres, z up, lowest point on z = 0, the x-y bounding box centred on the plate):
//   1. stood on its own ground (find_creature_ground), not on the drawing's up;
//   2. scaled to print_height_mm (walls are in mm, so the scale comes first and the rest works
//      at the final size; the last step rescales by a few per cent at most, which wall_margin
//      covers);
//   3. walls thickened to the printer's minimum, twice that where a part joins its parent;
//   4. cut flat just above its lowest point, as shallow as stands it (at most 3 mm at 80 mm),
//      the cut capped;
//   5. a plinth where no allowed cut reaches the tipping angle;
//   6. rescaled so that its height, base included, is print_height_mm;
//   7. its texture soft-proofed for a full-colour printer (FDM keeps filament matching).
// `report` is what report.json's `print` block states.
#pragma once

#include "pipeline/core/textured_mesh.h"
#include "pipeline/io/report_writer.h"
#include "pipeline/print/creature_ground.h"
#include "pipeline/print/printer_profile.h"
#include "pipeline/print/wall_thickness.h"

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cs {

struct PrintablePart {
  std::string name;
  int parent = -1;  // index into the parts, -1 for the root
};

struct MakePrintableOptions {
  PrinterProfile printer = PrinterProfile::kFdm;
  double print_height_mm = 80;
  Eigen::Vector2d plate_centre_mm{125.0, 105.0};
  double max_cut_mm_at_80 = 3.0;  // the flat base's cut, scaled with the height
  double min_tipping_deg = 10.0;
  double plinth_thickness_mm = 3.0;
  double wall_margin = 1.05;  // required walls are the minimum times this (final rescale, noise)
  std::filesystem::path icc_profile;   // full-colour printers; empty = default_cmyk_profile()
  std::optional<double> colour_boost;  // default printer_rules(printer).colour_boost
  CreatureGroundOptions ground;
  WallThicknessOptions walls;
};

struct PrintableToy {
  TexturedMesh toy;            // printer frame, millimetres
  std::vector<int> face_part;  // #F: part index, -1 flat-base cap, -2 plinth
  ReportPrint report;          // report.json's `print` block
  std::vector<std::string> warnings;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

PrintableToy make_printable(const TexturedMesh& creature, const std::vector<int>& face_part,
                            const std::vector<PrintablePart>& parts,
                            const MakePrintableOptions& options = {});

// The small-parts cylinder (16 CFR 1501.4, EN 71-1): 31.7 mm across, 57.1 mm at its deepest.
// True when a solid with these extents (any order, mm) fits inside it in some orientation.
bool fits_small_parts_cylinder(const Eigen::Vector3d& extents_mm);

}  // namespace cs
