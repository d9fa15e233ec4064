// Stage-level tests for surface inpainting: geodesic polar maps, disc features and distance,
// target parameterisation, Poisson solves and CPU voting.
#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/geodesic_polar_map.h"
#include "pipeline/texture/inpaint_surface.h"
#include "tests/pipeline/texture/inpaint_test_util.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <numeric>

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

}  // namespace
}  // namespace cs
