#include "pipeline/assembly/twin_texture_transfer.h"
#include "pipeline/build_creature.h"
#include "pipeline/modeling/model_part.h"
#include "tests/pipeline/assembly/twin_fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace cs {
namespace {

using testing::Similarity;

struct ErrorStats {
  double mean = 0, median = 0, max = 0;
};

ErrorStats stats(std::vector<double> e) {
  ErrorStats s;
  if (e.empty()) return s;
  for (double x : e) s.mean += x / static_cast<double>(e.size());
  std::sort(e.begin(), e.end());
  s.median = e[e.size() / 2];
  s.max = e.back();
  return s;
}

// Error (px) of the transferred coordinates against `expected` per far vertex.
ErrorStats coord_errors(const TwinTransfer& t, const Eigen::MatrixX2d& expected) {
  std::vector<double> e;
  for (Eigen::Index v = 0; v < expected.rows(); ++v)
    e.push_back((t.far_coords.row(v) - expected.row(v)).norm());
  const ErrorStats s = stats(e);
  std::printf(
      "[ twin     ] %s: coordinate error median %.2f mean %.2f max %.2f px (%zu vertices)\n",
      ::testing::UnitTest::GetInstance()->current_test_info()->name(), s.median, s.mean, s.max,
      e.size());
  return s;
}

void expect_no_flips(const TwinTransfer& t) {
  for (int h = 0; h < 2; ++h) {
    EXPECT_EQ(t.near_flips[h], 0) << "half " << h;
    EXPECT_EQ(t.far_initial_flips[h], 0) << "half " << h;
    EXPECT_EQ(t.far_flips[h], 0) << "half " << h;
  }
}

// Pairs advance by 0 or 1 in each sequence (never both 0), start at the junction pair and cover
// every sample once around.
void expect_monotone(const TwinTransfer& t, int samples) {
  ASSERT_FALSE(t.correspondences.empty());
  EXPECT_EQ(t.correspondences.front().near_sample, 0);
  EXPECT_EQ(t.correspondences.front().far_sample, 0);
  for (size_t k = 1; k < t.correspondences.size(); ++k) {
    const int di = t.correspondences[k].near_sample - t.correspondences[k - 1].near_sample;
    const int dj = t.correspondences[k].far_sample - t.correspondences[k - 1].far_sample;
    EXPECT_TRUE((di == 0 || di == 1) && (dj == 0 || dj == 1) && di + dj > 0) << k;
  }
  EXPECT_EQ(t.correspondences.back().near_sample, samples - 1);
  EXPECT_EQ(t.correspondences.back().far_sample, samples - 1);
}

// Near twin: a leg; far twin: the same mesh rotated, scaled and moved (its drawing coordinates
// still the near ones, as if it were covered), expected: the near twin's coordinates per vertex.
class SimilarLegs : public ::testing::Test {
 protected:
  void SetUp() override {
    near = testing::make_twin(testing::leg_outline(), {370, 600}, 1500);
    far = testing::warped_copy(near, [&](Eigen::Vector3d p) { return motion.apply(p); });
    far.drawing_coords.setZero();
    result = transfer_twin_texture(near, far);
    ASSERT_TRUE(result.ok()) << result.error;
  }
  Similarity motion{25 * M_PI / 180, 0.8, {-60, 140}};
  TwinSide near, far;
  TwinTransfer result;
};

TEST_F(SimilarLegs, CorrespondencesAreMonotoneFromTheJunctionPair) {
  expect_monotone(result, TwinTransferOptions{}.outline_samples);
  EXPECT_LT((result.correspondences.front().near_point - near.junction).norm(), 1.0);
  EXPECT_LT((result.correspondences.front().far_point - far.junction).norm(), 1.0);
}

TEST_F(SimilarLegs, MatchedSamplesAreTheSamePointsOfTheLeg) {
  // Sample spacing on the near outline is about 5.6 px.
  std::vector<double> e;
  for (const auto& c : result.correspondences) {
    const Eigen::Vector3d back = motion.inverse({c.far_point.x(), c.far_point.y(), 0});
    e.push_back((back.head<2>() - c.near_point).norm());
  }
  const ErrorStats s = stats(e);
  EXPECT_LT(s.median, 4.0);
  EXPECT_LT(s.max, 15.0);
}

TEST_F(SimilarLegs, FarTwinShowsTheNearTwinsCoordinates) {
  // Same connectivity, similar shapes: samples land on the same points of both legs and the
  // mean-value disc maps are similarity-invariant, so the transfer is exact.
  const ErrorStats s = coord_errors(result, near.drawing_coords);
  EXPECT_LT(s.median, 0.01) << s.mean << " " << s.max;
  EXPECT_LT(s.max, 0.05);
  expect_no_flips(result);
}

TEST(TwinTransfer, SlightlyBentTwinKeepsErrorsSmallAndFlipsZero) {
  const TwinSide near = testing::make_twin(testing::leg_outline(), {370, 600}, 1500);
  const Similarity motion{-15 * M_PI / 180, 1.1, {200, -30}};
  // Bend: the leg's lower part swings forward about the hip, up to ~12 degrees at the foot.
  TwinSide far = testing::warped_copy(near, [&](Eigen::Vector3d p) {
    const double depth = std::max(0.0, 600.0 - p.y()) / 180.0;
    const Eigen::Vector2d hip(370, 600);
    const Eigen::Vector2d xy = hip + Eigen::Rotation2Dd(0.2 * depth * depth) * (p.head<2>() - hip);
    return motion.apply({xy.x(), xy.y(), p.z()});
  });
  far.drawing_coords.setZero();
  const TwinTransfer t = transfer_twin_texture(near, far);
  ASSERT_TRUE(t.ok()) << t.error;
  expect_monotone(t, TwinTransferOptions{}.outline_samples);
  // The bend stretches the outer outline and compresses the inner one, so the matched samples are
  // off by up to about a sample spacing (5.6 px) and the disc maps are not exactly the bend: the
  // measured median is 2.8 px, max 5.6 px, on a 180 px leg.
  const ErrorStats s = coord_errors(t, near.drawing_coords);
  EXPECT_LT(s.median, 3.5) << s.mean << " " << s.max;
  EXPECT_LT(s.max, 8.0);
  expect_no_flips(t);
}

TEST(TwinTransfer, DifferentTriangulationsAgreeAtCorrespondingPoints) {
  const TwinSide near = testing::make_twin(testing::leg_outline(), {370, 600}, 1500);
  const Similarity motion{40 * M_PI / 180, 0.7, {100, 50}};
  std::vector<Eigen::Vector2d> outline;
  for (const auto& p : testing::leg_outline())
    outline.push_back(motion.apply({p.x(), p.y(), 0}).head<2>());
  TwinSide far = testing::make_twin(outline, motion.apply({370, 600, 0}).head<2>(), 700);
  Eigen::MatrixX2d expected(far.mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < far.mesh.V.rows(); ++v)
    expected.row(v) = testing::drawing_coords_of(motion.inverse(far.mesh.V.row(v).transpose()));
  // Measured (median, max px): mean-value 0.23, 1.8; cotangent 0.22, 1.6; uniform 0.30, 1.9.
  for (DiscWeights weights :
       {DiscWeights::kMeanValue, DiscWeights::kCotangent, DiscWeights::kUniform}) {
    SCOPED_TRACE(static_cast<int>(weights));
    TwinTransferOptions options;
    options.disc.weights = weights;
    const TwinTransfer t = transfer_twin_texture(near, far, options);
    ASSERT_TRUE(t.ok()) << t.error;
    const ErrorStats s = coord_errors(t, expected);
    EXPECT_LT(s.median, 0.6) << s.mean << " " << s.max;
    EXPECT_LT(s.max, 4.0);
    expect_no_flips(t);
  }
}

TEST(TwinTransfer, UpsideDownTwinStillMatchesTheJunctionTheRightWay) {
  // A tube barely wider at the top looks nearly the same both ways up; the far one is turned
  // by 180 degrees, scaled and triangulated differently.
  const TwinSide near = testing::make_twin(testing::tube_outline(), {270, 600}, 1200);
  const Similarity half_turn{M_PI, 0.9, {600, 1050}};
  std::vector<Eigen::Vector2d> outline;
  for (const auto& p : testing::tube_outline())
    outline.push_back(half_turn.apply({p.x(), p.y(), 0}).head<2>());
  TwinSide far = testing::make_twin(outline, half_turn.apply({270, 600, 0}).head<2>(), 800);
  Eigen::MatrixX2d expected(far.mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < far.mesh.V.rows(); ++v)
    expected.row(v) = testing::drawing_coords_of(half_turn.inverse(far.mesh.V.row(v).transpose()));
  const TwinTransfer t = transfer_twin_texture(near, far);
  ASSERT_TRUE(t.ok()) << t.error;
  expect_monotone(t, TwinTransferOptions{}.outline_samples);
  EXPECT_LT((t.correspondences.front().far_point - far.junction).norm(), 1.0);
  const ErrorStats s = coord_errors(t, expected);
  EXPECT_LT(s.median, 0.6) << s.mean << " " << s.max;
  EXPECT_LT(s.max, 4.0);
  expect_no_flips(t);

  // The junction decides: pinned at the far tube's other end, the tube comes out upside down.
  far.junction = half_turn.apply({270, 420, 0}).head<2>();
  const TwinTransfer wrong = transfer_twin_texture(near, far);
  ASSERT_TRUE(wrong.ok()) << wrong.error;
  EXPECT_GT(coord_errors(wrong, expected).median, 40.0);
}

TEST(TwinTransfer, KeyPairsOutOfCyclicOrderAreRefused) {
  const TwinSide near = testing::make_twin(testing::tube_outline(), {270, 600}, 300);
  const TwinSide far = near;
  TwinTransferOptions options;
  options.key_pairs = {{{246, 500}, {294, 500}}, {{294, 500}, {246, 500}}};
  const TwinTransfer t = transfer_twin_texture(near, far, options);
  EXPECT_FALSE(t.ok());
  EXPECT_NE(t.error.find("order"), std::string::npos) << t.error;
}

TEST(TwinTransfer, BadInputIsAnErrorNotACrash) {
  TwinSide near = testing::make_twin(testing::tube_outline(), {270, 600}, 300);
  TwinSide far = near;
  far.drawing_coords.resize(3, 2);
  EXPECT_NE(transfer_twin_texture(near, far).error, "");
  far = near;
  for (size_t v = 0; v < far.mirror.size(); ++v) far.mirror[v] = static_cast<int>(v);
  const TwinTransfer no_seam = transfer_twin_texture(near, far);
  EXPECT_NE(no_seam.error.find("far twin"), std::string::npos) << no_seam.error;
  far = near;
  far.mesh.F.conservativeResize(far.mesh.F.rows() - 1, 3);
  EXPECT_FALSE(transfer_twin_texture(near, far).ok());
  far = near;
  far.mesh.F(0, 0) = static_cast<int>(far.mesh.V.rows());
  EXPECT_FALSE(transfer_twin_texture(near, far).ok());
  // A seam vertex pulled across the tube to beyond its other side: the outline crosses itself.
  far = near;
  const MirrorHalves halves = split_mirror_halves(far.mesh, far.mirror);
  ASSERT_TRUE(halves.ok());
  const int spike = halves.seam[halves.seam.size() / 4];
  far.mesh.V(spike, 0) += far.mesh.V(spike, 0) < 270 ? 80 : -80;
  const TwinTransfer crossed = transfer_twin_texture(near, far);
  EXPECT_NE(crossed.error.find("self-intersecting"), std::string::npos) << crossed.error;
}

TEST(MirrorHalves, SplitsALegIntoTwoMirroredDiscsAlongACounterClockwiseSeam) {
  const TwinSide leg = testing::make_twin(testing::leg_outline(), {370, 600}, 500);
  const MirrorHalves halves = split_mirror_halves(leg.mesh, leg.mirror);
  ASSERT_TRUE(halves.ok()) << halves.error;
  EXPECT_EQ(halves.faces[0].rows(), halves.faces[1].rows());
  EXPECT_EQ(halves.faces[0].rows() + halves.faces[1].rows(), leg.mesh.F.rows());
  int seam_count = 0;
  for (size_t v = 0; v < leg.mirror.size(); ++v) seam_count += leg.mirror[v] == static_cast<int>(v);
  EXPECT_EQ(static_cast<int>(halves.seam.size()), seam_count);
  double area = 0;
  for (size_t k = 0; k < halves.seam.size(); ++k) {
    const Eigen::Vector3d a = leg.mesh.V.row(halves.seam[k]);
    const Eigen::Vector3d b = leg.mesh.V.row(halves.seam[(k + 1) % halves.seam.size()]);
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
  }
  EXPECT_GT(area, 0);
  // The front half (along the ccw seam) faces the viewer: its vertices have z >= 0.
  for (Eigen::Index f = 0; f < halves.faces[0].rows(); ++f)
    for (int c = 0; c < 3; ++c) EXPECT_GE(leg.mesh.V(halves.faces[0](f, c), 2), -1e-9);
}

}  // namespace
}  // namespace cs

namespace cs {
namespace {

// Twins modelled by the part modeller (FiberMesh, silhouette fit) through a PartResult; the far
// one from the outline and plane direction turned by 40 degrees and scaled by 0.8.
TwinSide modelled_twin(const std::vector<Eigen::Vector2d>& outline,
                       const Eigen::Vector2d& direction, double angle,
                       const Eigen::Vector2d& junction) {
  ModelPartOptions options;
  options.triangulation.target_triangles = 800;
  PartModeler modeler(options);
  PartInput input;
  input.outline = outline;
  input.orientation.direction = direction;
  input.orientation.angle_rad = angle;
  EXPECT_TRUE(modeler.build(input)) << modeler.error();
  PartResult part;
  part.mesh = modeler.model().mesh;
  part.mirror = modeler.topology().mirror;
  Eigen::MatrixX2d coords(part.mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < part.mesh.V.rows(); ++v)
    coords.row(v) = testing::drawing_coords_of(part.mesh.V.row(v).transpose());
  return twin_side(part, coords, junction);
}

TEST(TwinTransfer, ModelledTwinsInAndOutOfTheDrawingPlane) {
  const Similarity motion{40 * M_PI / 180, 0.8, {100, 50}};
  std::vector<Eigen::Vector2d> far_outline;
  for (const auto& p : testing::leg_outline())
    far_outline.push_back(motion.apply({p.x(), p.y(), 0}).head<2>());
  // Measured (median, max px): plane in the drawing plane 0.25, 1.3; turned by 0.5 rad 1.4, 5.1
  // (the modeller's fit of the turned shape differs between the two outlines by about that).
  for (const auto& [angle, median_px, max_px] :
       {std::tuple{0.0, 0.6, 3.0}, std::tuple{0.5, 2.5, 8.0}}) {
    SCOPED_TRACE(angle);
    const TwinSide near =
        modelled_twin(testing::leg_outline(), Eigen::Vector2d(0, 1), angle, {370, 600});
    const TwinSide far =
        modelled_twin(far_outline, Eigen::Rotation2Dd(motion.angle) * Eigen::Vector2d(0, 1), angle,
                      motion.apply({370, 600, 0}).head<2>());
    Eigen::MatrixX2d expected(far.mesh.V.rows(), 2);
    for (Eigen::Index v = 0; v < far.mesh.V.rows(); ++v)
      expected.row(v) = testing::drawing_coords_of(motion.inverse(far.mesh.V.row(v).transpose()));
    const TwinTransfer t = transfer_twin_texture(near, far);
    ASSERT_TRUE(t.ok()) << t.error;
    expect_monotone(t, TwinTransferOptions{}.outline_samples);
    const ErrorStats s = coord_errors(t, expected);
    EXPECT_LT(s.median, median_px) << s.mean << " " << s.max;
    EXPECT_LT(s.max, max_px);
    expect_no_flips(t);
  }
}

}  // namespace
}  // namespace cs
