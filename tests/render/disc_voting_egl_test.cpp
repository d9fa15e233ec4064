// The "egl" DiscVoter against the CPU reference on the voting problems that inpaint_surface builds
// (generated sphere and torus with known textures, tests/pipeline/texture/inpaint_test_util.h),
// its batching, its coexistence with the GLES mesh renderer, and its failures.
#include "render/disc_voting_egl.h"

#include "pipeline/export/mesh_renderer.h"
#include "pipeline/texture/inpaint_surface.h"
#include "pipeline/texture/texel_raster.h"
#include "render/gles_mesh_renderer.h"
#include "tests/pipeline/texture/inpaint_test_util.h"
#include "tests/render/test_meshes.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>

namespace cs::render {
namespace {

// Tolerances of the agreement (docs/inpainting.md, "EGL voting"): over texels both backends voted
// on (weight > 1e-3, inpaint_surface's threshold). Colour: L*a*b* distance; gradient: L*a*b*
// distance per texel step, x and y together; weight: absolute.
constexpr double kColourMean = 0.05, kColourP99 = 0.5;
constexpr double kGradientMean = 0.05, kGradientP99 = 0.5;
constexpr double kWeightMean = 1e-3, kWeightP99 = 1e-2;
constexpr double kCoverageMismatch = 0.002;  // share of voted texels only one backend voted on

// A vote as the assertions read it: true, or false with `*error` set.
bool voted(const PipelineExpected<void>& vote, std::string* error) {
  if (!vote && error) *error = vote.error().message;
  return vote.has_value();
}

// The voter, or null with `error` set.
std::unique_ptr<EglDiscVoter> make_voter(std::string& error,
                                         const EglDiscVoterOptions& options = {}) {
  auto voter = EglDiscVoter::create(options);
  if (!voter) {
    error = voter.error().message;
    return nullptr;
  }
  return std::move(*voter);
}

// One voter for the binary (context creation costs ~0.3 s on llvmpipe); null when no EGL.
EglDiscVoter* egl_voter(std::string* why = nullptr) {
  static std::string error;
  static std::unique_ptr<EglDiscVoter> voter = make_voter(error);
  if (why) *why = error;
  return voter.get();
}

#define REQUIRE_EGL_VOTER()                  \
  std::string egl_error;                     \
  EglDiscVoter* egl = egl_voter(&egl_error); \
  if (!egl) GTEST_SKIP() << "no EGL display for the voter: " << egl_error;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

double distance(const cv::Vec3f& a, const cv::Vec3f& b) { return cv::norm(a - b); }

struct Agreement {
  std::vector<double> colour, gradient, weight;
  long long voted = 0, mismatched = 0;

  void add(const VoteResult& cpu, const VoteResult& gpu) {
    for (int y = 0; y < cpu.weight.rows; ++y)
      for (int x = 0; x < cpu.weight.cols; ++x) {
        const float wc = cpu.weight.at<float>(y, x), wg = gpu.weight.at<float>(y, x);
        const bool vc = wc > 1e-3f, vg = wg > 1e-3f;
        if (!vc && !vg) continue;
        ++voted;
        weight.push_back(std::abs(wc - wg));
        if (vc != vg) {
          ++mismatched;
          continue;
        }
        colour.push_back(distance(cpu.colour.at<cv::Vec3f>(y, x), gpu.colour.at<cv::Vec3f>(y, x)));
        gradient.push_back(
            distance(cpu.grad_x.at<cv::Vec3f>(y, x), gpu.grad_x.at<cv::Vec3f>(y, x)));
        gradient.push_back(
            distance(cpu.grad_y.at<cv::Vec3f>(y, x), gpu.grad_y.at<cv::Vec3f>(y, x)));
      }
  }
};

// A DiscVoter for inpaint_surface that votes with both backends on every problem it is given,
// measures their agreement, and hands the CPU's votes on (so the run is the CPU run).
class ComparingVoter final : public DiscVoter {
 public:
  explicit ComparingVoter(EglDiscVoter& egl) : egl_(egl) {}
  std::string name() const override { return "cpu+egl"; }
  PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) override {
    VoteResult gpu;
    if (auto voted_gpu = egl_.vote(problem, gpu); !voted_gpu) {
      ADD_FAILURE() << "egl vote failed: " << voted_gpu.error().message;
      return voted_gpu;
    }
    if (auto voted_cpu = cpu_.vote(problem, result); !voted_cpu) return voted_cpu;
    EXPECT_EQ(gpu.weight.size(), result.weight.size());
    agreement.add(result, gpu);
    ++votes;
    last_cpu = result;
    last_gpu = gpu;
    return {};
  }
  Agreement agreement;
  int votes = 0;
  VoteResult last_cpu, last_gpu;

 private:
  EglDiscVoter& egl_;
  CpuDiscVoter cpu_;
};

std::filesystem::path output_dir() {
  const std::filesystem::path dir =
      std::filesystem::path(CS_BINARY_DIR) / "test_output" / "render" / "disc_voting";
  std::filesystem::create_directories(dir);
  return dir;
}

// Voted colour as BGR (black where nothing voted).
cv::Mat colour_image(const VoteResult& r) {
  cv::Mat bgr;
  cv::cvtColor(r.colour, bgr, cv::COLOR_Lab2BGR);
  cv::Mat out;
  bgr.convertTo(out, CV_8UC3, 255.0);
  out.setTo(cv::Scalar::all(0), r.weight <= 1e-3f);
  return out;
}

// CPU | EGL | 1000 x colour difference (dE) | 1e6 x weight difference, side by side (2x nearest).
void save_comparison(const std::string& name, const VoteResult& cpu, const VoteResult& gpu) {
  cv::Mat diff(cpu.weight.size(), CV_32F), wdiff;
  for (int y = 0; y < diff.rows; ++y)
    for (int x = 0; x < diff.cols; ++x)
      diff.at<float>(y, x) = static_cast<float>(
          1000.0 * distance(cpu.colour.at<cv::Vec3f>(y, x), gpu.colour.at<cv::Vec3f>(y, x)));
  cv::absdiff(cpu.weight, gpu.weight, wdiff);
  cv::Mat d8, w8, d3, w3;
  diff.convertTo(d8, CV_8U);
  wdiff.convertTo(w8, CV_8U, 1e6);
  cv::cvtColor(d8, d3, cv::COLOR_GRAY2BGR);
  cv::cvtColor(w8, w3, cv::COLOR_GRAY2BGR);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{colour_image(cpu), colour_image(gpu), d3, w3}, row);
  cv::resize(row, row, {}, 2, 2, cv::INTER_NEAREST);
  cv::imwrite((output_dir() / (name + ".png")).string(), row);
}

void expect_agreement(const std::string& scene_name, int max_iterations) {
  REQUIRE_EGL_VOTER();
  std::vector<cs::testing::InpaintScene> scenes = cs::testing::inpaint_scenes();
  auto it = std::find_if(scenes.begin(), scenes.end(),
                         [&](const auto& s) { return s.name == scene_name; });
  ASSERT_NE(it, scenes.end());
  cv::Rect free_rect;
  TexturedMesh holed = cs::testing::bake(it->mesh, it->field, 512, 128, &free_rect);
  cs::testing::cut_hole(holed, it->hole_center, it->hole_radius);
  InpaintOptions options;
  options.free_rect = free_rect;
  options.max_iterations_per_scale = max_iterations;
  ComparingVoter voter(*egl);
  const InpaintResult r = inpaint_surface(holed, options, &voter);
  for (const auto& w : r.warnings) ADD_FAILURE() << "warning: " << w;
  // Every scale voted (6, 4 and 2 edges), on thousands of texels.
  EXPECT_GE(voter.votes, 3);
  const Agreement& a = voter.agreement;
  ASSERT_GT(a.voted, 1000);
  save_comparison(scene_name, voter.last_cpu, voter.last_gpu);
  const double c_mean = mean(a.colour), c_p99 = percentile(a.colour, 0.99);
  const double g_mean = mean(a.gradient), g_p99 = percentile(a.gradient, 0.99);
  const double w_mean = mean(a.weight), w_p99 = percentile(a.weight, 0.99);
  const double mismatch = static_cast<double>(a.mismatched) / static_cast<double>(a.voted);
  std::printf(
      "[ %s ] %d votes, %lld texel votes: colour dE mean %.2e p99 %.2e max %.2e; gradient mean "
      "%.2e p99 %.2e; weight mean %.2e p99 %.2e; only one backend voted on %.3f%%\n",
      scene_name.c_str(), voter.votes, a.voted, c_mean, c_p99, percentile(a.colour, 1.0), g_mean,
      g_p99, w_mean, w_p99, 100 * mismatch);
  EXPECT_LT(c_mean, kColourMean);
  EXPECT_LT(c_p99, kColourP99);
  EXPECT_LT(g_mean, kGradientMean);
  EXPECT_LT(g_p99, kGradientP99);
  EXPECT_LT(w_mean, kWeightMean);
  EXPECT_LT(w_p99, kWeightP99);
  EXPECT_LT(mismatch, kCoverageMismatch);
}

TEST(EglDiscVoter, AgreesWithTheCpuOnAStripedSphere) { expect_agreement("sphere_stripes", 2); }

TEST(EglDiscVoter, AgreesWithTheCpuOnASpottedTorus) { expect_agreement("torus_spots", 2); }

// A voting problem from the first vote of an inpainting run, kept alive for direct calls.
struct CapturedRun {
  TexturedMesh holed;
  VoteResult reference;
  std::function<void(const VotingProblem&)> on_problem;
};

class CallbackVoter final : public DiscVoter {
 public:
  explicit CallbackVoter(std::function<void(const VotingProblem&)> fn) : fn_(std::move(fn)) {}
  std::string name() const override { return "callback"; }
  PipelineExpected<void> vote(const VotingProblem& problem, VoteResult& result) override {
    if (calls_++ == 0) fn_(problem);
    return cpu_.vote(problem, result);
  }

 private:
  std::function<void(const VotingProblem&)> fn_;
  CpuDiscVoter cpu_;
  int calls_ = 0;
};

// Runs one scale of inpainting on the striped sphere and calls `fn` with its first problem.
void with_first_problem(const std::function<void(const VotingProblem&)>& fn) {
  const cs::testing::InpaintScene scene = cs::testing::inpaint_scenes().front();
  cv::Rect free_rect;
  TexturedMesh holed = cs::testing::bake(scene.mesh, scene.field, 512, 128, &free_rect);
  cs::testing::cut_hole(holed, scene.hole_center, scene.hole_radius);
  InpaintOptions options;
  options.free_rect = free_rect;
  options.max_iterations_per_scale = 1;
  options.radius_min_edges = options.radius_max_edges;  // one scale
  CallbackVoter voter(fn);
  (void)inpaint_surface(holed, options, &voter);
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(EglDiscVoter, ManySmallBatchesVoteAsOneLargeBatch) {
  REQUIRE_EGL_VOTER();
  std::string error;
  EglDiscVoterOptions small;
  small.max_tile_image_size = 256;  // a few tiles per batch
  auto batched = make_voter(error, small);
  ASSERT_TRUE(batched) << error;
  bool ran = false;
  with_first_problem([&](const VotingProblem& problem) {
    ran = true;
    VoteResult one, many;
    ASSERT_TRUE(voted(egl->vote(problem, one), &error)) << error;
    const int one_calls = egl->last_draw_calls();
    ASSERT_TRUE(voted(batched->vote(problem, many), &error)) << error;
    EXPECT_LE(one_calls, 4) << problem.discs.size() << " discs";
    EXPECT_GE(batched->last_draw_calls(), 10);
    EXPECT_GT(cv::countNonZero(one.weight > 1e-3f), 1000);
    // The same texel sums in the same order. The weights depend on pixel positions only and are
    // the same floats; colours interpolate atlas coordinates at vertex positions whose clip-space
    // rounding depends on the tile image's size.
    EXPECT_TRUE(identical(one.weight, many.weight));
    const double dc = cv::norm(one.colour, many.colour, cv::NORM_INF),
                 dx = cv::norm(one.grad_x, many.grad_x, cv::NORM_INF),
                 dy = cv::norm(one.grad_y, many.grad_y, cv::NORM_INF);
    std::printf("one batch vs %d draw calls: max |colour| %.2e, |grad_x| %.2e, |grad_y| %.2e\n",
                batched->last_draw_calls(), dc, dx, dy);
    EXPECT_LT(dc, 0.01);
    EXPECT_LT(dx, 0.01);
    EXPECT_LT(dy, 0.01);
  });
  EXPECT_TRUE(ran);
}

// The CLI renders the preview (its own context, left current) after inpainting: both keep working
// in any order, and the votes do not change.
TEST(EglDiscVoter, CoexistsWithTheMeshRendererInOneProcess) {
  REQUIRE_EGL_VOTER();
  std::string error;
  auto created = make_gles_mesh_renderer();
  ASSERT_TRUE(created) << created.error().message;
  std::unique_ptr<MeshRenderer> renderer = std::move(*created);
  const TexturedMesh box = testing::coloured_box({-40, -30, -20}, {40, 30, 20});
  OrbitViewOptions view;
  view.yaw_degrees = 30;
  view.pitch_degrees = 20;
  const MeshCamera camera = orbit_camera(box.mesh, {96, 96}, view);
  auto render_once = [&] {
    const PipelineExpected<MeshRender> result = renderer->render(box, camera, MeshRenderOptions{});
    EXPECT_TRUE(result.has_value()) << result.error().message;
    return result ? result->image : cv::Mat();
  };
  with_first_problem([&](const VotingProblem& problem) {
    VoteResult before, after;
    const cv::Mat first = render_once();
    ASSERT_TRUE(voted(egl->vote(problem, before), &error))
        << error;                          // the renderer's context current
    const cv::Mat second = render_once();  // the voter's context current
    ASSERT_TRUE(voted(egl->vote(problem, after), &error)) << error;
    EXPECT_TRUE(identical(before.colour, after.colour));
    EXPECT_TRUE(identical(before.weight, after.weight));
    ASSERT_FALSE(first.empty());
    EXPECT_TRUE(identical(first, second));
    EXPECT_GT(cv::countNonZero(before.weight > 1e-3f), 1000);
  });
}

// Runs fn on the first voting problem (which has a cache key) with a voter of its own.
void with_keyed_problem(const std::function<void(EglDiscVoter&, const VotingProblem&)>& fn) {
  std::string error;
  auto voter = make_voter(error);
  ASSERT_TRUE(voter) << error;
  bool ran = false;
  with_first_problem([&](const VotingProblem& problem) {
    ran = true;
    ASSERT_NE(problem.cache_key, 0u);
    fn(*voter, problem);
  });
  EXPECT_TRUE(ran);
}

// Under one cache key the second vote draws no tile and votes the same; with key 0 every distinct
// source disc is drawn again, with the same result.
TEST(EglDiscVoter, KeepsTilesUnderACacheKeyAndVotesTheSame) {
  REQUIRE_EGL_VOTER();
  with_keyed_problem([&](EglDiscVoter& voter, const VotingProblem& problem) {
    std::string error;
    std::set<const GeodesicDisc*> sources;
    for (const VoteDisc& vd : problem.discs) sources.insert(vd.source);
    VoteResult first, second, uncached;
    ASSERT_TRUE(voted(voter.vote(problem, first), &error)) << error;
    EXPECT_EQ(voter.last_new_tiles(), sources.size());
    ASSERT_TRUE(voted(voter.vote(problem, second), &error)) << error;
    EXPECT_EQ(voter.last_new_tiles(), 0u);
    EXPECT_TRUE(identical(first.colour, second.colour));
    EXPECT_TRUE(identical(first.grad_x, second.grad_x));
    EXPECT_TRUE(identical(first.weight, second.weight));
    VotingProblem fresh = problem;
    fresh.cache_key = 0;
    ASSERT_TRUE(voted(voter.vote(fresh, uncached), &error)) << error;
    EXPECT_EQ(voter.last_new_tiles(), sources.size());
    EXPECT_TRUE(identical(first.weight, uncached.weight));
    EXPECT_TRUE(identical(first.colour, uncached.colour));
    EXPECT_GT(cv::countNonZero(first.weight > 1e-3f), 1000);
  });
}

// Target texels change after every vote; tiles kept under a key must not carry them. The first
// problem's source discs hold target faces in their outer rings, so a tile that drew them would
// vote the old colours after the change.
TEST(EglDiscVoter, KeptTilesIgnoreTargetTexelsThatChangeBetweenVotes) {
  REQUIRE_EGL_VOTER();
  with_keyed_problem([&](EglDiscVoter& voter, const VotingProblem& problem) {
    std::string error;
    const std::vector<std::uint8_t>& target = *problem.target_faces;
    size_t rims_with_target_faces = 0;
    std::set<const GeodesicDisc*> seen;
    for (const VoteDisc& vd : problem.discs) {
      if (!seen.insert(vd.source).second) continue;
      for (int face : vd.source->face_ids)
        if (face >= 0 && target[static_cast<size_t>(face)]) {
          ++rims_with_target_faces;
          break;
        }
    }
    ASSERT_GT(rims_with_target_faces, 0u) << "the check needs source discs next to the hole";
    VoteResult before, after, reference;
    ASSERT_TRUE(voted(voter.vote(problem, before), &error)) << error;
    // Every texel of a target face turns a loud magenta, as a vote would rewrite it.
    cv::Mat changed = problem.lab.clone();
    const TexturedMesh& mesh = *problem.mesh;
    for (int f = 0; f < mesh.face_uv.rows(); ++f) {
      if (!target[static_cast<size_t>(f)]) continue;
      Eigen::Vector2f t[3];
      for (int k = 0; k < 3; ++k)
        t[k] = texel_of(mesh, mesh.face_uv(f, k), changed.cols, changed.rows);
      rasterise_texels(t[0], t[1], t[2], 0, 0, changed.cols, changed.rows,
                       [&](int x, int y, float, float, float) {
                         changed.at<cv::Vec3f>(y, x) = cv::Vec3f(60, 90, -60);
                       });
    }
    VotingProblem next = problem;
    next.lab = changed;
    ASSERT_TRUE(voted(voter.vote(next, after), &error)) << error;
    EXPECT_EQ(voter.last_new_tiles(), 0u);
    // The same votes as before, and as the CPU reference on the changed atlas.
    EXPECT_TRUE(identical(before.colour, after.colour));
    EXPECT_TRUE(identical(before.weight, after.weight));
    CpuDiscVoter cpu(1);
    ASSERT_TRUE(voted(cpu.vote(next, reference), &error)) << error;
    cv::Mat diff;
    cv::absdiff(after.colour, reference.colour, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LT(worst, 0.02) << "L*a*b* units";
    std::printf("largest colour difference to the CPU after the change: %.3g\n", worst);
  });
}

TEST(EglDiscVoter, NoDiscsVoteNothing) {
  REQUIRE_EGL_VOTER();
  TexturedMesh mesh = testing::coloured_box({0, 0, 0}, {10, 10, 10});
  std::vector<std::uint8_t> flags(static_cast<size_t>(mesh.mesh.F.rows()), 1);
  VotingProblem problem;
  problem.mesh = &mesh;
  problem.lab = cv::Mat(16, 16, CV_32FC3, cv::Scalar(50, 10, -10));
  problem.target_faces = &flags;
  problem.roi = cv::Rect(2, 3, 9, 7);
  std::string error;
  VoteResult r;
  ASSERT_TRUE(voted(egl->vote(problem, r), &error)) << error;
  ASSERT_EQ(r.weight.size(), cv::Size(9, 7));
  EXPECT_EQ(cv::countNonZero(r.weight), 0);
  EXPECT_EQ(cv::norm(r.colour, cv::NORM_INF), 0);
}

TEST(EglDiscVoter, RefusesAnIncompleteProblemWithAReason) {
  REQUIRE_EGL_VOTER();
  VotingProblem problem;  // no mesh, no atlas
  VoteResult r;
  std::string error;
  EXPECT_FALSE(voted(egl->vote(problem, r), &error));
  EXPECT_NE(error.find("incomplete problem"), std::string::npos) << error;
  EXPECT_EQ(egl->name(), "egl");
  // What it runs on (the voter exists only with float targets and float blending).
  std::printf("%s, %s\n", egl->context().gl_renderer().c_str(),
              egl->context().gl_version().c_str());
  EXPECT_TRUE(egl->context().has_gl_extension("GL_EXT_color_buffer_float"));
  EXPECT_TRUE(egl->context().has_gl_extension("GL_EXT_float_blend"));
}

TEST(EglDiscVoter, AnUnknownPlatformFailsWithItsName) {
  const char* old = std::getenv("CS_EGL_PLATFORM");
  const std::string saved = old ? old : "";
  setenv("CS_EGL_PLATFORM", "no-such-platform", 1);
  std::string error;
  auto voter = make_voter(error);
  if (old)
    setenv("CS_EGL_PLATFORM", saved.c_str(), 1);
  else
    unsetenv("CS_EGL_PLATFORM");
  EXPECT_FALSE(voter);
  EXPECT_NE(error.find("no-such-platform"), std::string::npos) << error;
}

}  // namespace
}  // namespace cs::render
