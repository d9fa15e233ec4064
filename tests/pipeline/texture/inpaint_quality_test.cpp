// Inpainting quality against ground truth on generated surfaces with known textures (issue #4):
// remove a region, inpaint, compare with the Poisson-only baseline; stripes keep their period;
// the seam is no stronger than the texture's own gradients; odd inputs end in a known state.
#include "pipeline/texture/inpaint_surface.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>

namespace cs {
namespace {

using namespace cs::testing;

struct Outcome {
  RegionQuality poisson, inpainted;
  SeamMeasure seam, truth_seam;
  InpaintResult result;
};

Outcome run_scene(const InpaintScene& s) {
  cv::Rect free_rect;
  const TexturedMesh truth = bake(s.mesh, s.field, 512, 128, &free_rect);
  TexturedMesh holed = truth;
  holed.texture = truth.texture.clone();
  cut_hole(holed, s.hole_center, s.hole_radius);
  InpaintOptions options;
  options.free_rect = free_rect;
  CpuDiscVoter cpu;
  Outcome o;
  options.poisson_only = true;
  o.poisson = region_quality(inpaint_surface(holed, options, &cpu).mesh, s.field);
  options.poisson_only = false;
  o.result = inpaint_surface(holed, options, &cpu);
  o.inpainted = region_quality(o.result.mesh, s.field);
  o.seam = seam_gradient(o.result.mesh);
  TexturedMesh truth_flagged = truth;
  truth_flagged.ill_textured = holed.ill_textured;
  o.truth_seam = seam_gradient(truth_flagged);
  return o;
}

class InpaintQuality : public ::testing::TestWithParam<int> {};

TEST_P(InpaintQuality, BeatsPoissonAndLeavesNoSeam) {
  const InpaintScene scene = inpaint_scenes()[static_cast<size_t>(GetParam())];
  const Outcome o = run_scene(scene);
  RecordProperty("psnr_poisson", std::to_string(o.poisson.psnr));
  RecordProperty("psnr_inpainted", std::to_string(o.inpainted.psnr));
  std::printf("%s: PSNR %.2f -> %.2f dB, SSIM %.3f -> %.3f, seam %.2f vs source %.2f\n",
              scene.name.c_str(), o.poisson.psnr, o.inpainted.psnr, o.poisson.ssim,
              o.inpainted.ssim, o.seam.boundary, o.seam.source);
  for (const auto& w : o.result.warnings) std::printf("  warning: %s\n", w.c_str());
  for (size_t i = 0; i < o.result.stats.target_discs.size(); ++i)
    std::printf("  scale %zu: %d target, %d source discs\n", i, o.result.stats.target_discs[i],
                o.result.stats.source_discs[i]);
  std::printf("  %d iterations, %.1f%% of the area, %d charts\n", o.result.stats.iterations,
              100 * o.result.stats.inpainted_fraction, o.result.stats.charts);
  ASSERT_GT(o.inpainted.texels, 1000);
  EXPECT_TRUE(o.result.warnings.empty());
  EXPECT_GT(o.inpainted.psnr, o.poisson.psnr + 3.0);
  // SSIM: at least half of the baseline's gap to 1 closed.
  EXPECT_GT(o.inpainted.ssim, o.poisson.ssim + 0.5 * (1 - o.poisson.ssim));
  // Seam: the mean colour gradient across the target's boundary edges. Measured on the ground truth
  // the same edges already read above the source region's mean (the boundary is not a random
  // sample of edges), so the bound is the larger of the two, plus 5%.
  std::printf("  seam: inpainted %.2f, ground truth %.2f, source region %.2f\n", o.seam.boundary,
              o.truth_seam.boundary, o.seam.source);
  EXPECT_LE(o.seam.boundary, 1.05 * std::max(o.seam.source, o.truth_seam.boundary));
}

INSTANTIATE_TEST_SUITE_P(GeneratedSurfaces, InpaintQuality, ::testing::Range(0, 6),
                         [](const auto& param_info) {
                           return inpaint_scenes()[static_cast<size_t>(param_info.param)].name;
                         });

TEST(InpaintStripes, ContinueThroughTheHoleAtTheSamePeriod) {
  const Eigen::Vector3d direction(0, 0.3, 1);
  const double period = 24;
  cv::Rect free_rect;
  const ColourField field = stripes(direction, period);
  TexturedMesh holed = bake(icosphere(4, 100), field, 512, 128, &free_rect);
  cut_hole(holed, {100, 0, 0}, 45);
  InpaintOptions options;
  options.free_rect = free_rect;
  CpuDiscVoter cpu;
  const InpaintResult result = inpaint_surface(holed, options, &cpu);
  const StripeFit fit = stripe_period(result.mesh, field, direction, period);
  std::printf("stripe period %.2f (truth %.2f), amplitude %.2f of the truth's\n", fit.period,
              period, fit.relative_amplitude);
  EXPECT_NEAR(fit.period, period, 0.1 * period);
  EXPECT_GT(fit.relative_amplitude, 0.6);
  // The Poisson fill does not carry the stripes.
  options.poisson_only = true;
  const StripeFit flat =
      stripe_period(inpaint_surface(holed, options, &cpu).mesh, field, direction, period);
  EXPECT_LT(flat.relative_amplitude, 0.3);
}

TEST(InpaintSurface, ChartsSitInTheFreeRectAtTheDrawingsDensity) {
  cv::Rect free_rect;
  TexturedMesh holed = bake(icosphere(4, 100), spots(30, 8), 512, 128, &free_rect);
  cut_hole(holed, {0, 0, 100}, 35);
  InpaintOptions options;
  options.free_rect = free_rect;
  options.poisson_only = true;
  CpuDiscVoter cpu;
  const InpaintResult result = inpaint_surface(holed, options, &cpu);
  const TexturedMesh& m = result.mesh;
  const int W = m.texture.cols, H = m.texture.rows;
  auto density = [&](int f) {
    const Eigen::Vector2d a = m.uv.row(m.face_uv(f, 0)), b = m.uv.row(m.face_uv(f, 1)),
                          c = m.uv.row(m.face_uv(f, 2));
    const double texels =
        0.5 * std::abs((b - a).x() * (c - a).y() - (c - a).x() * (b - a).y()) * W * H;
    const Eigen::Vector3d p = m.mesh.V.row(m.mesh.F(f, 0)), q = m.mesh.V.row(m.mesh.F(f, 1)),
                          r = m.mesh.V.row(m.mesh.F(f, 2));
    return std::sqrt(texels / (0.5 * (q - p).cross(r - p).norm()));
  };
  std::vector<double> source, target;
  for (int f = 0; f < m.num_faces(); ++f) {
    (m.ill_textured[f] ? target : source).push_back(density(f));
    if (!m.ill_textured[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const double x = m.uv(m.face_uv(f, k), 0) * W, y = (1 - m.uv(m.face_uv(f, k), 1)) * H;
      EXPECT_TRUE(free_rect.contains(cv::Point2d(x, y)));
    }
  }
  std::sort(source.begin(), source.end());
  std::sort(target.begin(), target.end());
  ASSERT_FALSE(target.empty());
  // Median target density at least the median source density (the charts are sized to it).
  EXPECT_GE(target[target.size() / 2], 0.99 * source[source.size() / 2]);
  EXPECT_GT(target.front(), 0.0);  // no flipped or degenerate chart faces
  EXPECT_NEAR(result.stats.inpainted_fraction, static_cast<double>(target.size()) / m.num_faces(),
              0.01);  // near-uniform faces
}

TEST(InpaintSurface, SameResultForEveryThreadCount) {
  // Discs, feature updates and voting run on several threads; the fill must not depend on how
  // many (work is split per disc, and voting per band of atlas rows in disc order).
  cv::Rect free_rect;
  TexturedMesh holed = bake(icosphere(3, 100), stripes({0, 0.3, 1}, 24), 256, 64, &free_rect);
  cut_hole(holed, {100, 0, 0}, 35);
  InpaintOptions options;
  options.free_rect = free_rect;
  options.max_iterations_per_scale = 2;
  std::vector<InpaintResult> results;
  for (int threads : {1, 2, 3}) {
    options.threads = threads;
    CpuDiscVoter cpu(threads);
    results.push_back(inpaint_surface(holed, options, &cpu));
  }
  ASSERT_GT(results[0].stats.iterations, 0);
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(results[i].stats.energies, results[0].stats.energies);
    EXPECT_EQ(cv::norm(results[i].mesh.texture, results[0].mesh.texture, cv::NORM_INF), 0.0)
        << "threads " << i + 1;
  }
}

TEST(InpaintSurface, OddInputsEndInAKnownState) {
  cv::Rect free_rect;
  const TexturedMesh baked = bake(icosphere(3, 100), spots(30, 8), 256, 64, &free_rect);
  InpaintOptions options;
  options.free_rect = free_rect;
  CpuDiscVoter cpu;
  {  // No target region: nothing happens.
    const InpaintResult r = inpaint_surface(baked, options, &cpu);
    EXPECT_EQ(r.stats.inpainted_fraction, 0.0);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_EQ(r.mesh.uv.rows(), baked.uv.rows());
    EXPECT_EQ(cv::norm(r.mesh.texture, baked.texture, cv::NORM_INF), 0.0);
  }
  {  // Target covers almost everything: Poisson fill and a warning.
    TexturedMesh m = baked;
    m.texture = baked.texture.clone();
    m.ill_textured.assign(static_cast<size_t>(m.num_faces()), 1);
    for (int f = 0; f < 20; ++f) m.ill_textured[f] = 0;
    const InpaintResult r = inpaint_surface(m, options, &cpu);
    EXPECT_GT(r.stats.inpainted_fraction, 0.9);
    EXPECT_EQ(r.stats.iterations, 0);
    EXPECT_FALSE(r.warnings.empty());
  }
  {  // No voter: the CPU votes, with a warning.
    TexturedMesh m = baked;
    m.texture = baked.texture.clone();
    cut_hole(m, {100, 0, 0}, 30);
    const InpaintResult r = inpaint_surface(m, options, nullptr);
    EXPECT_EQ(r.stats.voter, "cpu");
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.front().find("CPU"), std::string::npos);
  }
  {  // Malformed input: unchanged, with a warning, no exception.
    TexturedMesh m = baked;
    m.ill_textured.assign(3, 1);
    const InpaintResult r = inpaint_surface(m, options, &cpu);
    EXPECT_FALSE(r.warnings.empty());
    EXPECT_EQ(r.mesh.uv.rows(), baked.uv.rows());
    m.ill_textured.assign(static_cast<size_t>(m.num_faces()), 1);
    m.texture = cv::Mat();
    EXPECT_FALSE(inpaint_surface(m, options, &cpu).warnings.empty());
  }
  {  // A free rectangle far too small: charts shrink, with a warning.
    TexturedMesh m = baked;
    m.texture = baked.texture.clone();
    cut_hole(m, {100, 0, 0}, 30);
    options.free_rect = cv::Rect(0, 250, 40, 6);
    const InpaintResult r = inpaint_surface(m, options, &cpu);
    EXPECT_FALSE(r.warnings.empty());
  }
  {  // No free rectangle: the atlas grows at the bottom, the old texels keep their place.
    TexturedMesh m = baked;
    m.texture = baked.texture.clone();
    cut_hole(m, {100, 0, 0}, 30);
    options.free_rect = cv::Rect();
    options.poisson_only = true;
    const InpaintResult r = inpaint_surface(m, options, &cpu);
    EXPECT_GT(r.mesh.texture.rows, baked.texture.rows);
    EXPECT_EQ(r.mesh.texture.cols, baked.texture.cols);
    const int f = 0;  // a source face far from the hole at (100, 0, 0)
    ASSERT_FALSE(r.mesh.ill_textured[f]);
    for (int k = 0; k < 3; ++k) {
      const double row_before = (1 - baked.uv(baked.face_uv(f, k), 1)) * baked.texture.rows;
      const double row_after = (1 - r.mesh.uv(r.mesh.face_uv(f, k), 1)) * r.mesh.texture.rows;
      EXPECT_NEAR(row_before, row_after, 1e-6);
    }
  }
}

}  // namespace
}  // namespace cs
