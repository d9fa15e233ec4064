#include "pipeline/io/report_writer.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace cs {
namespace {
nlohmann::ordered_json checks_json(const MeshChecks& c) {
  nlohmann::ordered_json j;
  j["vertices"] = c.vertices;
  j["faces"] = c.faces;
  j["closed"] = c.closed;
  j["manifold"] = c.manifold;
  j["self_intersections"] = c.self_intersections;
  j["components"] = c.components;
  j["volume"] = c.volume;
  return j;
}
double rounded(double x, double unit) { return std::round(x / unit) * unit; }
}  // namespace

std::string report_json(const BuildReport& r) {
  nlohmann::ordered_json j;
  j["format"] = "creatureshop.report";
  j["version"] = 1;
  j["mesh"] = checks_json(r.mesh);
  j["mesh"]["consistently_oriented"] = r.mesh.consistently_oriented;
  j["mesh"]["objects"] = r.objects;
  j["parts"] = nlohmann::ordered_json::array();
  for (const auto& p : r.parts) {
    nlohmann::ordered_json jp;
    jp["name"] = p.name;
    // "+ 0.0" turns -0 into 0.
    jp["plane"]["normal"] = {p.plane.normal.x() + 0.0, p.plane.normal.y() + 0.0,
                             p.plane.normal.z() + 0.0};
    jp["plane"]["offset"] = p.plane.offset + 0.0;
    jp["vertices"] = p.vertices;
    jp["mirrored_from"] = p.mirrored_from ? nlohmann::ordered_json(*p.mirrored_from) : nullptr;
    jp["orientation_source"] = p.orientation_source;
    if (p.orientation_source == "auto")
      jp["auto_asymmetry_px"] = rounded(p.auto_asymmetry_px, 1e-3);
    jp["constraints"] = {{"silhouette", p.silhouette_constraints},
                         {"landmark", p.landmark_constraints},
                         {"midline", p.midline_constraints}};
    jp["mesh"] = checks_json(p.checks);
    jp["placement"] = {{"rule", p.placement.rule}, {"dz", rounded(p.placement.dz, 1e-3) + 0.0}};
    jp["fallbacks"] = nlohmann::ordered_json::array();
    bool weakened = false;
    for (const ReportFallback& f : p.fallbacks) {
      jp["fallbacks"].push_back(
          {{"stage", f.stage}, {"step", f.step}, {"weakens_annotation", f.weakens_annotation}});
      weakened = weakened || f.weakens_annotation;
    }
    jp["annotations_weakened"] = weakened;
    j["parts"].push_back(jp);
  }
  if (r.texture) {
    j["texture"] = {{"width", r.texture->width},
                    {"height", r.texture->height},
                    {"density", rounded(r.texture->density, 1e-4)},
                    {"inpainted_fraction", rounded(r.texture->inpainted_fraction, 1e-4)},
                    {"ill_textured_fraction", rounded(r.texture->ill_textured_fraction, 1e-4)}};
  } else {
    j["texture"] = nullptr;
  }
  if (r.inpaint) {
    const ReportInpaint& in = *r.inpaint;
    j["inpaint"] = {{"voter", in.voter},
                    {"target_texels", in.target_texels},
                    {"scales", in.scales},
                    {"iterations", in.iterations},
                    {"phases_ms",
                     {{"parameterization", rounded(in.parameterization_ms, 0.01)},
                      {"discs", rounded(in.discs_ms, 0.01)},
                      {"search", rounded(in.search_ms, 0.01)},
                      {"vote", rounded(in.vote_ms, 0.01)},
                      {"poisson", rounded(in.poisson_ms, 0.01)}}}};
  }
  if (r.print) {
    const ReportPrint& p = *r.print;
    j["print"] = {
        {"printer", p.printer},
        {"up", {rounded(p.up[0], 1e-6), rounded(p.up[1], 1e-6), rounded(p.up[2], 1e-6)}},
        {"height_mm", rounded(p.height_mm, 1e-3)},
        {"base",
         {{"cut_mm", rounded(p.cut_mm, 1e-3)},
          {"contact_area_mm2", rounded(p.contact_area_mm2, 0.01)},
          {"plinth", p.plinth}}},
        {"rest_tilt_deg", rounded(p.rest_tilt_deg, 0.01)},
        {"tipping_angle_deg", rounded(p.tipping_angle_deg, 0.01)},
        {"min_wall_mm",
         {{"before", rounded(p.min_wall_before_mm, 1e-3)},
          {"after", rounded(p.min_wall_after_mm, 1e-3)}}},
        {"thickened_area_share", rounded(p.thickened_area_share, 1e-4)},
        {"thin_area_mm2", rounded(p.thin_area_mm2, 0.01)},
        {"small_parts", p.small_parts},
        {"colour",
         {{"profile", p.colour_profile}, {"mean_dE_to_gamut", rounded(p.mean_dE_to_gamut, 0.01)}}}};
  }
  for (const auto& [stage, ms] : r.timings_ms) j["timings_ms"][stage] = rounded(ms, 0.01);
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

}  // namespace cs
