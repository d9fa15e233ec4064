// report.json (contract cli.md): what was built and how long each stage took.
#pragma once

#include "pipeline/core/plane.h"
#include "pipeline/mesh/mesh_checks.h"

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cs {

struct ReportPlacement {
  std::string rule;  // how the part's depth was found (paper 5.2)
  double dz = 0;     // its move along Z, pixels, depth_offset included
};

// A repair that made a part buildable (pipeline/modeling/part_fallbacks.h and the positioning
// and union stages): the stage, what changed, and whether an annotation gave way.
struct ReportFallback {
  std::string stage;  // "model", "position" or "union"
  std::string step;
  bool weakens_annotation = false;
};

struct ReportPart {
  std::string name;
  Plane plane;
  int vertices = 0;
  std::optional<std::string> mirrored_from;
  std::string orientation_source;  // "annotation", "inherited", "auto", "default"
  double auto_asymmetry_px = 0.0;
  int silhouette_constraints = 0;
  int landmark_constraints = 0;
  int midline_constraints = 0;
  MeshChecks checks;  // of this part alone
  ReportPlacement placement;
  std::vector<ReportFallback> fallbacks;  // in the order they fired; empty: built as annotated
};

struct ReportTexture {
  int width = 0, height = 0;         // the atlas, texels
  double density = 0;                // atlas texels per drawing pixel on the drawing's crop
  double inpainted_fraction = 0;     // share of the surface area inpainting filled
  double ill_textured_fraction = 0;  // share of the surface area seen neither directly nor mirrored
};

// How inpainting went (paper 5.1): the voting backend, the work and each phase's time.
struct ReportInpaint {
  std::string voter;  // "egl", "cpu", or empty when nothing was voted (Poisson fill only)
  int target_texels = 0, scales = 0, iterations = 0;
  double parameterization_ms = 0, discs_ms = 0, search_ms = 0, vote_ms = 0, poisson_ms = 0;
};

// The printable toy (report.json `print`, contract cli.md; pipeline/print/make_printable.h).
struct ReportPrint {
  std::string printer = "fdm";
  std::array<double, 3> up{0, 1, 0};  // the creature's up, unit, drawing frame: the printer's z
  double height_mm = 0;
  double cut_mm = 0, contact_area_mm2 = 0;
  bool plinth = false;
  double rest_tilt_deg = 0, tipping_angle_deg = 0;
  double min_wall_before_mm = 0, min_wall_after_mm = 0, thickened_area_share = 0;
  double thin_area_mm2 = 0;  // surface still thinner than the printer's minimum (tips, creases)
  std::vector<std::string> small_parts;  // appendages that could break off and be swallowed
  std::string colour_profile = "none";
  double mean_dE_to_gamut = 0;
};

struct BuildReport {
  MeshChecks mesh;  // measured on the written creature.obj
  int objects = 0;  // `o` records in creature.obj
  std::vector<ReportPart> parts;
  std::optional<ReportTexture> texture;                    // null while no texture is written
  std::optional<ReportInpaint> inpaint;                    // absent with --no-inpaint
  std::optional<ReportPrint> print;                        // the printable toy
  std::vector<std::pair<std::string, double>> timings_ms;  // in stage order, "total" last
  std::vector<std::string> warnings;
};

std::string report_json(const BuildReport& report);

}  // namespace cs
