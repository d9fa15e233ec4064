// Stage-level tests for surface inpainting: geodesic polar maps, disc features and distance,
// target parameterisation, Poisson solves and CPU voting.
#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/disc_voting.h"
#include "pipeline/texture/geodesic_polar_map.h"
#include "pipeline/texture/inpaint_surface.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace cs {
namespace {

using namespace cs::testing;

TEST(GeodesicPolarMap, DistancesAndAnglesMatchTheSphere) {
  const double R = 100;
  const TriMesh sphere = icosphere(4, R);
  const SurfaceTopology topology = surface_topology(sphere);
  const double radius = 6 * topology.mean_edge;
  double worst_distance = 0, worst_angle = 0;
  for (int center : {0, 17, 1234}) {
    const GeodesicDisc disc = geodesic_polar_map(sphere, topology, center, radius);
    ASSERT_EQ(disc.vertices[0], center);
    const Eigen::Vector3d c = sphere.V.row(center).normalized();
    // Angles between two vertices seen from the centre, compared with the tangent-plane angle.
    const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitZ() - c.z() * c).normalized(),
                          e2 = c.cross(e1);
    double offset = 0;
    bool have_offset = false;
    for (size_t i = 1; i < disc.vertices.size(); ++i) {
      const Eigen::Vector3d p = sphere.V.row(disc.vertices[i]).normalized();
      const double geodesic = R * std::acos(std::clamp(c.dot(p), -1.0, 1.0));
      if (geodesic > radius) continue;
      worst_distance =
          std::max(worst_distance, std::abs(disc.coords[i].norm() - geodesic) / topology.mean_edge);
      const double truth = std::atan2((p - c).dot(e2), (p - c).dot(e1));
      const double local = std::atan2(disc.coords[i].y(), disc.coords[i].x());
      if (geodesic < 2 * topology.mean_edge) continue;
      if (!have_offset) {
        offset = truth - local;
        have_offset = true;
      }
      worst_angle =
          std::max(worst_angle, std::abs(std::remainder(truth - local - offset, 2 * M_PI)));
    }
  }
  EXPECT_LT(worst_distance, 0.35);  // mean edge lengths
  EXPECT_LT(worst_angle, 0.2);      // radians: counter-clockwise, no mirror
}

TEST(DiscFeatures, SamplesCoverTheDiscAtTheirRadii) {
  const double R = 100;
  const TriMesh sphere = icosphere(4, R);
  const SurfaceTopology topology = surface_topology(sphere);
  const double radius = 6 * topology.mean_edge;
  const DiscSampling sampling;
  for (int center : {0, 17, 1234}) {
    const GeodesicDisc disc = geodesic_polar_map(sphere, topology, center, radius);
    const auto samples = disc_sample_points(disc, sampling);
    ASSERT_EQ(samples.size(), static_cast<size_t>(sampling.angles * sampling.radii));
    const Eigen::Vector3d c = sphere.V.row(center).normalized();
    for (int j = 0; j < sampling.angles; ++j)
      for (int k = 1; k <= sampling.radii; ++k) {
        const SurfacePoint& s = samples[j * sampling.radii + k - 1];
        ASSERT_GE(s.face, 0) << "sample " << j << "," << k << " off the disc";
        const Eigen::Vector3d p =
            ((1 - s.b1 - s.b2) * sphere.V.row(sphere.F(s.face, 0)) +
             s.b1 * sphere.V.row(sphere.F(s.face, 1)) + s.b2 * sphere.V.row(sphere.F(s.face, 2)))
                .transpose();
        const double geodesic = R * std::acos(std::clamp(c.dot(p.normalized()), -1.0, 1.0));
        EXPECT_NEAR(geodesic, radius * k / sampling.radii, 0.4 * topology.mean_edge);
      }
  }
}

TEST(TargetParameterization, ChartsAreInjectiveAndDoNotOverlap) {
  cv::Rect free_rect;
  const TexturedMesh baked = bake(icosphere(4, 100), stripes({0, 0, 1}, 16), 512, 128, &free_rect);
  const int W = baked.texture.cols, H = baked.texture.rows;
  cv::Mat cover(H, W, CV_32S, cv::Scalar(0));
  std::vector<int> all(static_cast<size_t>(baked.num_faces()));
  std::iota(all.begin(), all.end(), 0);
  for_each_texel(baked, all, [&](int x, int y, int, float, float) { ++cover.at<int>(y, x); });
  int overlapping = 0, flipped = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) overlapping += cover.at<int>(y, x) > 1;
  for (int f = 0; f < baked.num_faces(); ++f) {
    const Eigen::Vector2d a = baked.uv.row(baked.face_uv(f, 0)),
                          b = baked.uv.row(baked.face_uv(f, 1)),
                          c = baked.uv.row(baked.face_uv(f, 2));
    flipped += ((b - a).x() * (c - a).y() - (c - a).x() * (b - a).y()) <= 0;
  }
  EXPECT_EQ(flipped, 0);
  EXPECT_LT(overlapping, 20);  // texel centres exactly on shared edges only
  for (int f = 0; f < baked.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const double v = baked.uv(baked.face_uv(f, k), 1);
      EXPECT_GT((1 - v) * H, 0);
      EXPECT_LT((1 - v) * H, free_rect.y);  // charts stay out of the free rows
    }
}

// Votes the disc at `q` (matched by the rotation-invariant distance) onto the faces of the disc
// at `p`, and returns the mean L*a*b* error of the voted texels against the baked texture.
double vote_error(const TexturedMesh& baked, int p, int q, int* rotation_out) {
  const SurfaceTopology topology = surface_topology(baked.mesh);
  const double radius = 5 * topology.mean_edge;
  const GeodesicDisc dp = geodesic_polar_map(baked.mesh, topology, p, radius);
  const GeodesicDisc dq = geodesic_polar_map(baked.mesh, topology, q, radius);
  const cv::Mat lab = bgr_to_lab(baked.texture);
  const SurfaceTexture texture{&baked, lab};
  const DiscSampling sampling;
  std::vector<float> fp(static_cast<size_t>(sampling.angles * sampling.radii * 5)), fq(fp.size());
  disc_features(texture, disc_sample_points(dp, sampling), sampling, radius, 1.0, fp.data());
  disc_features(texture, disc_sample_points(dq, sampling), sampling, radius, 1.0, fq.data());
  int rotation = 0;  // by the feature distance unless *rotation_out >= 0 forces one
  disc_distance(fq.data(), fp.data(), nullptr, sampling, 1e30f, &rotation);
  if (rotation_out && *rotation_out >= 0) rotation = *rotation_out;  // forced rotation
  if (rotation_out) *rotation_out = rotation;
  std::vector<std::uint8_t> target(static_cast<size_t>(baked.num_faces()), 0);
  for (int f : dp.face_ids) target[f] = 1;
  VotingProblem problem;
  problem.mesh = &baked;
  problem.lab = lab;
  problem.target_faces = &target;
  problem.roi = cv::Rect(0, 0, lab.cols, lab.rows);
  problem.discs.push_back({&dp, &dq, static_cast<float>(2 * M_PI * rotation / sampling.angles)});
  problem.sigma = static_cast<float>(radius / 2);
  problem.texels_per_unit = 2.0f;
  CpuDiscVoter voter;
  VoteResult votes;
  const auto voted = voter.vote(problem, votes);
  EXPECT_TRUE(voted) << voted.error().message;
  double sum = 0;
  int n = 0;
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x) {
      if (votes.weight.at<float>(y, x) < 0.2f) continue;  // the rim, where few texels vote
      sum += cv::norm(votes.colour.at<cv::Vec3f>(y, x) - lab.at<cv::Vec3f>(y, x));
      ++n;
    }
  EXPECT_GT(n, 100);
  return n ? sum / n : 1e9;
}

// The mesh twice, as two unconnected copies on the same texels: a disc of the second copy is the
// first copy's disc as a source outside the target (a source disc never holds target faces).
TexturedMesh two_copies(const TexturedMesh& m) {
  TexturedMesh two = m;
  const auto nv = m.mesh.V.rows(), nf = m.mesh.F.rows();
  two.mesh.V.resize(2 * nv, 3);
  two.mesh.V << m.mesh.V, m.mesh.V;
  two.mesh.F.resize(2 * nf, 3);
  two.mesh.F << m.mesh.F, (m.mesh.F.array() + static_cast<int>(nv)).matrix();
  two.face_uv.resize(2 * nf, 3);
  two.face_uv << m.face_uv, m.face_uv;
  if (!m.ill_textured.empty())
    two.ill_textured.insert(two.ill_textured.end(), m.ill_textured.begin(), m.ill_textured.end());
  return two;
}

TEST(CpuDiscVoting, ReproducesTheTextureThroughARotatedMatch) {
  // Stripes across z: every disc on the equator looks the same up to a rotation.
  const TriMesh sphere = icosphere(4, 100);
  cv::Rect free_rect;
  const TexturedMesh baked = bake(sphere, stripes({0, 0, 1}, 30), 512, 0, &free_rect);
  // Two vertices on the equator (z = 0 exactly) a quarter turn apart.
  int p = -1, q = -1;
  double best_p = 1e9, best_q = 1e9;
  for (int v = 0; v < sphere.V.rows(); ++v) {
    if (std::abs(sphere.V(v, 2)) > 1e-9) continue;
    const double dp = (sphere.V.row(v) - Eigen::RowVector3d(100, 0, 0)).norm();
    const double dq = (sphere.V.row(v) - Eigen::RowVector3d(0, 100, 0)).norm();
    if (dp < best_p) best_p = dp, p = v;
    if (dq < best_q) best_q = dq, q = v;
  }
  ASSERT_GE(p, 0);
  ASSERT_NE(p, q);
  // The disc onto itself (from the second copy): bilinear error only.
  EXPECT_LT(vote_error(two_copies(baked), p, p + static_cast<int>(sphere.V.rows()), nullptr), 2.0);
  // Through another disc: the rotation the feature distance picks must be the one whose vote
  // reproduces the texture best (a sign or mirror slip in voting picks a wrong one), and clearly
  // so. The residual is the 2 pi / 16 quantisation of the angle.
  int chosen = -1;
  vote_error(baked, p, q, &chosen);
  std::vector<double> errors;
  for (int l = 0; l < 16; ++l) {
    int r = l;
    errors.push_back(vote_error(baked, p, q, &r));
  }
  const int best =
      static_cast<int>(std::min_element(errors.begin(), errors.end()) - errors.begin());
  EXPECT_EQ(best, chosen);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_LT(errors[chosen], 0.4 * sorted[8]);
}

TEST(DiscFeatures, DistanceIsRotationInvariant) {
  const DiscSampling sampling;
  const int n = sampling.angles, m = sampling.radii;
  std::vector<float> a(static_cast<size_t>(n * m * 5)), b(a.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = static_cast<float>(std::sin(0.37 * i) * 20);
  const int shift = 5;  // b(theta_j) = a(theta_j + shift)
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < m * 5; ++k) b[(j * m) * 5 + k] = a[(((j + shift) % n) * m) * 5 + k];
  int rotation = -1;
  EXPECT_NEAR(disc_distance(a.data(), b.data(), nullptr, sampling, 1e30f, &rotation), 0.0f, 1e-4f);
  EXPECT_EQ(rotation, shift);
  // Early exit: a bound below the true distance returns a value above the bound.
  std::vector<float> c(a.size());
  for (size_t i = 0; i < c.size(); ++i) c[i] = static_cast<float>(std::cos(0.11 * i) * 20);
  EXPECT_GT(disc_distance(a.data(), c.data(), nullptr, sampling, 1.0f, nullptr), 1.0f);
}

TEST(DiscFeatures, RingSumsBoundTheDistanceAtEveryRotation) {
  // Random discs: the rotation-invariant bound the search prunes with never exceeds the distance.
  const DiscSampling sampling;
  const int n = sampling.angles, m = sampling.radii;
  std::mt19937 rng(7);
  std::normal_distribution<float> value(0.0f, 10.0f);
  std::vector<float> s(static_cast<size_t>(n * m * kDiscChannels)), t(s.size());
  std::vector<float> rs(static_cast<size_t>(m * kDiscChannels)), rt(rs.size());
  int tight = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const float offset = static_cast<float>(trial % 10);  // discs that differ by a mean shift too
    for (size_t i = 0; i < s.size(); ++i) {
      s[i] = value(rng);
      t[i] = 0.3f * s[i] + value(rng) * 0.5f + offset;
    }
    disc_ring_sums(s.data(), sampling, rs.data());
    disc_ring_sums(t.data(), sampling, rt.data());
    const float bound = disc_distance_lower_bound(rs.data(), rt.data(), m);
    const float d = disc_distance(s.data(), t.data(), nullptr, sampling, 1e30f, nullptr);
    EXPECT_LE(bound, d * (1 + 1e-5f) + 1e-3f);
    if (bound > 0.5f * d) ++tight;
  }
  EXPECT_GT(tight, 20);  // and it is not vacuous: for mean-shifted discs it prunes
}

TEST(GeodesicPolarMap, TruncatedMapEqualsTheMapAtTheSmallerRadius) {
  const TriMesh sphere = icosphere(4, 100);
  const SurfaceTopology topology = surface_topology(sphere);
  for (int center : {0, 17, 1234}) {
    const GeodesicDisc big = geodesic_polar_map(sphere, topology, center, 6 * topology.mean_edge,
                                                /*with_faces=*/false);
    EXPECT_TRUE(big.faces.empty());
    for (double r_edges : {4.0, 2.0}) {
      const double radius = r_edges * topology.mean_edge;
      const GeodesicDisc direct = geodesic_polar_map(sphere, topology, center, radius);
      const GeodesicDisc cut = truncate_disc(big, sphere, topology, radius);
      ASSERT_EQ(cut.vertices, direct.vertices);
      for (size_t i = 0; i < cut.coords.size(); ++i)
        EXPECT_EQ(cut.coords[i], direct.coords[i]) << "vertex " << cut.vertices[i];
      EXPECT_EQ(cut.face_ids, direct.face_ids);
      EXPECT_TRUE(std::is_sorted(cut.distances.begin(), cut.distances.end()));
      EXPECT_EQ(cut.vertices.front(), center);
      EXPECT_GT(cut.faces.size(), 0u);
    }
  }
}

}  // namespace
}  // namespace cs
