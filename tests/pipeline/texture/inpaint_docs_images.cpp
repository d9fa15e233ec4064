// Writes the docs/inpainting/ figures and prints the quality table: for each generated surface
// and texture, the ground truth, the hole, the Poisson-only baseline and the inpainted result,
// side by side. Usage: inpaint_docs_images OUT_DIR [scene]
#include "pipeline/texture/inpaint_surface.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace cs;
using namespace cs::testing;

namespace {

void label(cv::Mat& image, const std::string& text) {
  cv::putText(image, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar::all(0), 2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [scene]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  const std::string only = argc > 2 ? argv[2] : "";
  const std::vector<InpaintScene> scenes = inpaint_scenes();
  std::printf("%-18s %7s %7s %9s %9s %8s %8s %8s %9s\n", "scene", "area%", "texels", "PSNR_poi",
              "PSNR_inp", "SSIM_poi", "SSIM_inp", "seam/src", "time_s");
  for (const auto& s : scenes) {
    if (!only.empty() && s.name != only) continue;
    cv::Rect free_rect;
    TexturedMesh truth = bake(s.mesh, s.field, 512, 128, &free_rect);
    TexturedMesh holed = truth;
    holed.texture = truth.texture.clone();
    cut_hole(holed, s.hole_center, s.hole_radius);
    InpaintOptions options;
    options.free_rect = free_rect;
    if (const char* w = std::getenv("CS_INPAINT_GRADIENT_WEIGHT"))
      options.poisson_gradient_weight = std::stof(w);
    options.poisson_only = true;
    CpuDiscVoter cpu;
    const InpaintResult poisson = inpaint_surface(holed, options, &cpu);
    options.poisson_only = false;
    const InpaintResult inpainted = inpaint_surface(holed, options, &cpu);
    const RegionQuality qp = region_quality(poisson.mesh, s.field),
                        qi = region_quality(inpainted.mesh, s.field);
    const SeamMeasure seam = seam_gradient(inpainted.mesh);
    TexturedMesh truth_flagged = truth;
    truth_flagged.ill_textured = holed.ill_textured;
    const SeamMeasure truth_seam = seam_gradient(truth_flagged);
    std::printf("  seam: inpainted %.2f / %.2f, ground truth %.2f / %.2f\n", seam.boundary,
                seam.source, truth_seam.boundary, truth_seam.source);
    const auto& st = inpainted.stats;
    std::printf(
        "%-18s %7.2f %7d %9.2f %9.2f %8.3f %8.3f %8.2f %9.2f  (discs %.2f search %.2f vote %.2f "
        "poisson %.2f, "
        "%d iters)\n",
        s.name.c_str(), 100 * st.inpainted_fraction, qi.texels, qp.psnr, qi.psnr, qp.ssim, qi.ssim,
        seam.boundary / seam.source,
        st.parameterization_s + st.discs_s + st.search_s + st.vote_s + st.poisson_s, st.discs_s,
        st.search_s, st.vote_s, st.poisson_s, st.iterations);
    for (size_t i = 0; i < st.target_discs.size(); ++i)
      std::printf("  scale %zu: %d target discs, %d source discs\n", i, st.target_discs[i],
                  st.source_discs[i]);
    for (double e : st.energies) std::printf("  energy %.1f\n", e);
    for (const auto& w : inpainted.warnings) std::printf("  warning: %s\n", w.c_str());
    const int size = 360;
    std::vector<cv::Mat> panels = {
        render_view(truth, s.view, size), render_view(holed, s.view, size),
        render_view(poisson.mesh, s.view, size), render_view(inpainted.mesh, s.view, size)};
    label(panels[0], "ground truth");
    label(panels[1], "hole (target)");
    label(panels[2], "Poisson only");
    label(panels[3], "inpainted");
    cv::Mat row;
    cv::hconcat(panels, row);
    cv::imwrite(out + "/" + s.name + ".png", row);
    // One atlas, to show the new chart in the free rows at the bottom.
    if (s.name == "sphere_stripes") cv::imwrite(out + "/" + s.name + "_atlas.png", inpainted.mesh.texture);
  }
  return 0;
}
