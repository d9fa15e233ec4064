#include "pipeline/print/printer_profile.h"

namespace cs {

const char* to_string(PrinterProfile profile) {
  switch (profile) {
    case PrinterProfile::kFdm:
      return "fdm";
    case PrinterProfile::kPolyjet:
      return "polyjet";
    case PrinterProfile::kBinderJet:
      return "binder-jet";
  }
  return "fdm";
}

std::optional<PrinterProfile> parse_printer_profile(std::string_view name) {
  for (PrinterProfile p :
       {PrinterProfile::kFdm, PrinterProfile::kPolyjet, PrinterProfile::kBinderJet})
    if (name == to_string(p)) return p;
  return std::nullopt;
}

PrinterRules printer_rules(PrinterProfile profile) {
  switch (profile) {
    case PrinterProfile::kFdm:
      return {1.2, 2.0, false, 0.0};
    case PrinterProfile::kPolyjet:
      return {1.0, 0.8, true, 0.15};
    case PrinterProfile::kBinderJet:
      return {3.0, 3.0, true, 0.25};
  }
  return {};
}

}  // namespace cs
