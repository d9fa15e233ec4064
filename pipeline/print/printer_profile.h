// The printer technologies the toy is made printable for, and their design rules (issue #15):
// the thinnest wall and the smallest feature each prints reliably, and whether it prints colour.
#pragma once

#include <optional>
#include <string_view>

namespace cs {

enum class PrinterProfile { kFdm, kPolyjet, kBinderJet };

struct PrinterRules {
  double min_wall_mm = 1.2;     // thinnest wall that prints and survives handling
  double min_feature_mm = 2.0;  // smallest free-standing feature
  bool full_colour = false;     // true: the texture is printed, so it is soft-proofed
  double colour_boost = 0.0;    // default pre-compensation of dark, dull prints (0..1)
};

// "fdm", "polyjet", "binder-jet".
const char* to_string(PrinterProfile profile);
std::optional<PrinterProfile> parse_printer_profile(std::string_view name);

// FDM with a 0.4 mm nozzle: walls >= 1.2 mm, features >= 2 mm, colour by filaments.
// PolyJet: walls >= 1.0 mm, features >= 0.8 mm. Binder-jet sandstone: walls >= 3 mm.
PrinterRules printer_rules(PrinterProfile profile);

}  // namespace cs
