// Quantisation and painting on the generated toy: known regions come out in the right
// filament, nothing below the printable minimum survives, Delta E per region is reported, and
// the painting codes decode to the filament of the texture underneath.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/export/print_transform.h"
#include "pipeline/print/filament_preview.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_painting.h"
#include "render/gles_mesh_renderer.h"
#include "tests/pipeline/print/generated_toy.h"

using namespace cs;
using cs::testing::kToyCentre;
using cs::testing::kToyHalf;

namespace {

constexpr double kMmPerPixel = 0.2;  // 40 mm print height for the 200 px toy

Eigen::Vector3d centroid_rel(const TexturedMesh& m, int f) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) c += m.mesh.V.row(m.mesh.F(f, k)).transpose();
  return c / 3 - Eigen::Vector3d(kToyCentre, kToyCentre, 0);
}

int filament_of(const std::array<std::uint8_t, 3>& colour) {
  const auto filaments = cs::testing::toy_filaments();
  int best = 0;
  double best_d = 1e300;
  for (int k = 0; k < static_cast<int>(filaments.size()); ++k) {
    const double d = delta_e76(srgb_to_lab(colour), srgb_to_lab(filaments[k].srgb));
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

// The printable colour at p if it is the same 3 px around p on the surface, else -1.
int robust_expected(const Eigen::Vector3d& p) {
  const int at = filament_of(cs::testing::toy_colour(p, true));
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(std::abs(p[axis]) - kToyHalf) < 1e-6) continue;  // the face's own axis
    for (double d : {-3.0, 3.0}) {
      Eigen::Vector3d q = p;
      q[axis] = std::clamp(q[axis] + d, -kToyHalf, kToyHalf);
      if (filament_of(cs::testing::toy_colour(q, true)) != at) return -1;
    }
  }
  return at;
}

class ToyQuantisation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    toy_ = new TexturedMesh(cs::testing::make_toy_cube(40));
    FilamentQuantisationOptions options;
    options.mm_per_unit = kMmPerPixel;
    options.min_region_area_mm2 = 4.0;
    options.min_region_width_mm = 1.0;
    q_ = new FilamentQuantisation(
        quantise_to_filaments(*toy_, cs::testing::toy_filaments(), options));
  }
  static void TearDownTestSuite() {
    delete toy_;
    delete q_;
  }
  static TexturedMesh* toy_;
  static FilamentQuantisation* q_;
};
TexturedMesh* ToyQuantisation::toy_ = nullptr;
FilamentQuantisation* ToyQuantisation::q_ = nullptr;

}  // namespace

TEST_F(ToyQuantisation, KnownRegionsGetTheirFilament) {
  ASSERT_TRUE(q_->error.empty()) << q_->error;
  ASSERT_EQ(q_->face_filament.size(), static_cast<std::size_t>(toy_->num_faces()));
  int checked = 0, wrong = 0;
  for (int f = 0; f < toy_->num_faces(); ++f) {
    const int expected = robust_expected(centroid_rel(*toy_, f));
    if (expected < 0) continue;
    ++checked;
    if (q_->face_filament[f] != expected) {
      ++wrong;
      const Eigen::Vector3d c = centroid_rel(*toy_, f);
      std::printf("face %d at (%.1f %.1f %.1f): %d, expected %d\n", f, c.x(), c.y(), c.z(),
                  q_->face_filament[f], expected);
    }
  }
  EXPECT_GT(checked, toy_->num_faces() * 8 / 10);
  EXPECT_EQ(wrong, 0) << "of " << checked;
  // The four printable colour areas are there as regions: red, blue, green disc, yellow square.
  std::array<double, 5> area{};
  for (const FilamentRegion& r : q_->regions) area[r.filament] += r.area_mm2;
  EXPECT_NEAR(area[2], M_PI * 6 * 6, 8.0);     // the disc: radius 30 px = 6 mm
  EXPECT_NEAR(area[3], 12 * 12 + 8 * 8, 8.0);  // back square 12 mm, top blob 8 mm
  EXPECT_EQ(area[4], 0.0);                     // white is loaded but nowhere in the texture
  EXPECT_NEAR(area[0] + area[1] + area[2] + area[3], 6 * 40.0 * 40.0, 1e-6);
}

TEST_F(ToyQuantisation, NoIslandOrSliverBelowThePrintableMinimum) {
  EXPECT_GT(q_->regions_before_cleanup, static_cast<int>(q_->regions.size()));
  EXPECT_GE(q_->regions_merged, 2);          // the dot and the stripe at least
  EXPECT_GT(q_->thin_faces_reassigned, 20);  // the blob's tail: 7 x 1 mm, 2 faces per mm^2
  for (const FilamentRegion& r : q_->regions) {
    if (r.perimeter_mm == 0) continue;
    EXPECT_GE(r.area_mm2, 4.0) << "filament " << r.filament;
    EXPECT_GE(2 * r.area_mm2 / r.perimeter_mm, 1.0) << "filament " << r.filament;
  }
  // Where the dot and the stripe were, the surrounding colour is printed.
  for (int f = 0; f < toy_->num_faces(); ++f) {
    const Eigen::Vector3d p = centroid_rel(*toy_, f);
    const bool on_dot = p.z() > kToyHalf - 1e-6 && std::hypot(p.x() - 50, p.y() - 50) < 4;
    const bool on_stripe =
        p.x() > kToyHalf - 1e-6 && std::abs(p.z() - 12.5) < 2.5 && p.y() > -60 && p.y() < 40;
    // The tail of the top blob goes, but for a stub of about a face next to the blob.
    const bool on_tail =
        p.y() > kToyHalf - 1e-6 && p.x() > 66 && p.x() < 95 && p.z() > -45 && p.z() < -40;
    if (on_dot || on_stripe || on_tail) {
      EXPECT_NE(q_->face_filament[f], 3) << "face " << f;
    }
  }
}

TEST_F(ToyQuantisation, ReportsDeltaEOfEachRegion) {
  const auto filaments = cs::testing::toy_filaments();
  // Texture red (205,45,40) vs filament red (211,47,47), and so on.
  const std::array<std::array<std::uint8_t, 3>, 4> texture = {
      {{205, 45, 40}, {30, 80, 180}, {50, 140, 60}, {245, 200, 60}}};
  for (const FilamentRegion& r : q_->regions) {
    ASSERT_LT(r.filament, 4);
    const double truth =
        delta_e76(srgb_to_lab(texture[r.filament]), srgb_to_lab(filaments[r.filament].srgb));
    std::printf("region filament %-6s faces %5d area %8.1f mm^2 Delta E76 %5.2f (texture %5.2f)\n",
                filaments[r.filament].name.c_str(), r.faces, r.area_mm2, r.delta_e, truth);
    // Border faces mix colours a little; the big regions stay close to the truth.
    if (r.area_mm2 > 100) {
      EXPECT_NEAR(r.delta_e, truth, 3.0);
    }
    EXPECT_GT(r.delta_e, 0.0);
  }
}

TEST_F(ToyQuantisation, PaintingFollowsTheTextureAcrossBorders) {
  MmuPaintingOptions options;
  options.mm_per_unit = kMmPerPixel;
  options.max_depth = 3;
  options.min_subtriangle_edge_mm = 0.1;
  const MmuPainting painting = paint_filaments(*toy_, cs::testing::toy_filaments(), *q_, options);
  ASSERT_EQ(painting.face_code.size(), static_cast<std::size_t>(toy_->num_faces()));
  EXPECT_GT(painting.split_faces, 50);  // the red/blue border at Y_rel = 13.7 cuts cells
  double agree = 0, total = 0;
  for (int f = 0; f < toy_->num_faces(); ++f) {
    std::vector<PaintedPart> parts;
    ASSERT_TRUE(decode_mmu_segmentation(painting.face_code[f], &parts)) << painting.face_code[f];
    double covered = 0;
    for (const PaintedPart& part : parts) {
      EXPECT_GE(part.state, 1);
      EXPECT_LE(part.state, 5);
      const Eigen::Matrix3d& b = part.barycentric;
      const double area = 0.5 * std::abs((b(1, 1) - b(0, 1)) * (b(2, 2) - b(0, 2)) -
                                         (b(2, 1) - b(0, 1)) * (b(1, 2) - b(0, 2)));
      covered += area / 0.5;
      if (parts.size() == 1) continue;
      // A split face: the part's state is the texture's filament at its centre.
      const Eigen::RowVector3d bc = b.colwise().mean();
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) p += bc(k) * toy_->mesh.V.row(toy_->mesh.F(f, k)).transpose();
      p -= Eigen::Vector3d(kToyCentre, kToyCentre, 0);
      total += area;
      if (filament_of(cs::testing::toy_colour(p, true)) == part.state - 1) agree += area;
    }
    EXPECT_NEAR(covered, 1.0, 1e-9);
  }
  ASSERT_GT(total, 0);
  EXPECT_GT(agree / total, 0.9);
}

TEST(MmuPainting, LeafCodesMatchPrusaSlicerStates) {
  EXPECT_EQ(mmu_leaf_code(1), "4");
  EXPECT_EQ(mmu_leaf_code(2), "8");
  EXPECT_EQ(mmu_leaf_code(3), "0C");
  EXPECT_EQ(mmu_leaf_code(5), "2C");
  std::vector<PaintedPart> parts;
  // Split once: child 0 (the v0 corner) extruder 2, the others extruder 1; children are
  // written 3, 2, 1, 0 and the string is reversed.
  ASSERT_TRUE(decode_mmu_segmentation("84443", &parts));
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[3].state, 2);
  EXPECT_EQ(parts[3].barycentric.row(0), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(parts[0].state, 1);
  EXPECT_FALSE(decode_mmu_segmentation("8444", &parts));  // a child missing
  EXPECT_FALSE(decode_mmu_segmentation("4x", &parts));
}

TEST(FilamentQuantisation, RefusesBadInput) {
  TexturedMesh empty;
  EXPECT_FALSE(quantise_to_filaments(empty, cs::testing::toy_filaments()).error.empty());
  const TexturedMesh toy = cs::testing::make_toy_cube(4, 16);
  std::vector<Filament> one = {{"red", {255, 0, 0}}};
  EXPECT_NE(quantise_to_filaments(toy, one).error.find("2 to 5"), std::string::npos);
  TexturedMesh broken = toy;
  broken.face_uv(0, 0) = 100000;
  EXPECT_FALSE(quantise_to_filaments(broken, cs::testing::toy_filaments()).error.empty());
}

TEST(PrintTransform, MapsDrawingUpToPrinterZ) {
  const TexturedMesh toy = cs::testing::make_toy_cube(2, 8);
  const PrintTransform t = print_transform(toy.mesh.V, {40.0, {125, 105}});
  EXPECT_DOUBLE_EQ(t.scale, 0.2);
  const TriMesh print = to_print_frame(toy.mesh, t);
  const Eigen::Vector3d lo = print.V.colwise().minCoeff(), hi = print.V.colwise().maxCoeff();
  EXPECT_NEAR(lo.z(), 0, 1e-9);
  EXPECT_NEAR(hi.z(), 40, 1e-9);
  EXPECT_NEAR((lo.x() + hi.x()) / 2, 125, 1e-9);
  EXPECT_NEAR((lo.y() + hi.y()) / 2, 105, 1e-9);
  // Drawing +Y (up) is printer +Z; drawing +Z (toward the viewer) is printer -Y.
  const Eigen::Vector3d up =
      t.apply(Eigen::Vector3d(150, 250, 0)) - t.apply(Eigen::Vector3d(150, 150, 0));
  EXPECT_NEAR(up.z(), 20, 1e-9);
  const Eigen::Vector3d front =
      t.apply(Eigen::Vector3d(150, 150, 100)) - t.apply(Eigen::Vector3d(150, 150, 0));
  EXPECT_NEAR(front.y(), -20, 1e-9);
}

MeshRenderer& egl_renderer() {
  static std::unique_ptr<MeshRenderer> instance = [] {
    render::register_mesh_renderers();
    PipelineExpected<std::unique_ptr<MeshRenderer>> created = create_mesh_renderer("egl");
    if (!created) ADD_FAILURE() << created.error().message;
    return created ? std::move(*created) : nullptr;
  }();
  if (!instance) throw std::runtime_error("no renderer");
  return *instance;
}

// Where drawing-frame point p lands in a panel of the preview (mesh_renderer.h's camera).
cv::Point project(const MeshCamera& camera, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = camera.rotation * (p - camera.pivot);
  return cv::Point(static_cast<int>(camera.pivot_pixel.x() + camera.scale * q.x()),
                   static_cast<int>(camera.pivot_pixel.y() - camera.scale * q.y()));
}

TEST_F(ToyQuantisation, FilamentColouredMeshIsThePaintedParts) {
  MmuPaintingOptions options;
  options.mm_per_unit = kMmPerPixel;
  const auto filaments = cs::testing::toy_filaments();
  const MmuPainting painting = paint_filaments(*toy_, filaments, *q_, options);
  const FilamentColouredMesh coloured = filament_coloured_mesh(*toy_, painting, filaments);
  EXPECT_EQ(coloured.undecodable, 0);
  ASSERT_EQ(coloured.mesh.num_faces(), painting.leaves);
  EXPECT_GT(painting.leaves, toy_->num_faces());  // border faces were split
  EXPECT_EQ(check_renderable(coloured.mesh), "");
  // The same surface: equal area, and every part's palette texel is its filament's colour.
  auto area = [](const TriMesh& m) {
    double a = 0;
    for (int f = 0; f < m.F.rows(); ++f) {
      const Eigen::Vector3d u = m.V.row(m.F(f, 1)) - m.V.row(m.F(f, 0)),
                            v = m.V.row(m.F(f, 2)) - m.V.row(m.F(f, 0));
      a += 0.5 * u.cross(v).norm();
    }
    return a;
  };
  EXPECT_NEAR(area(coloured.mesh.mesh), area(toy_->mesh), 1e-6 * area(toy_->mesh));
  std::vector<int> per_filament(filaments.size(), 0);
  for (int f = 0; f < coloured.mesh.num_faces(); ++f) {
    const Eigen::Vector2d uv = coloured.mesh.uv.row(coloured.mesh.face_uv(f, 0));
    const cv::Vec3b texel = coloured.mesh.texture.at<cv::Vec3b>(
        static_cast<int>((1 - uv.y()) * coloured.mesh.texture.rows),
        static_cast<int>(uv.x() * coloured.mesh.texture.cols));
    const auto& rgb = filaments[coloured.face_filament[f]].srgb;
    ASSERT_EQ(texel, cv::Vec3b(rgb[2], rgb[1], rgb[0])) << f;
    ++per_filament[coloured.face_filament[f]];
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(per_filament[k], 0) << k;
  EXPECT_EQ(per_filament[4], 0);  // white is loaded but not painted
  // Corners are shared like the input's: no more vertices than parts' distinct corners need.
  EXPECT_LT(coloured.mesh.mesh.V.rows(), 3 * coloured.mesh.num_faces() / 2);
}

TEST_F(ToyQuantisation, PreviewShowsTextureBesideFilaments) {
  MmuPaintingOptions options;
  options.mm_per_unit = kMmPerPixel;
  const auto filaments = cs::testing::toy_filaments();
  const MmuPainting painting = paint_filaments(*toy_, filaments, *q_, options);
  FilamentPreviewOptions view;
  view.panel_px = 400;
  view.yaw_deg = 0;  // straight at the front, so the disc and the dot are in view
  view.pitch_deg = 0;
  const PipelineExpected<FilamentPreviewImage> front =
      render_filament_preview(egl_renderer(), *toy_, painting, filaments, view);
  ASSERT_TRUE(front.has_value()) << front.error().message;
  const cv::Mat& image = front->image;
  ASSERT_EQ(image.cols, 800);
  ASSERT_EQ(image.rows, 470);
  const cv::Point down(0, front->panel_top), across(400, 0);
  cv::imwrite(std::string(CS_BINARY_DIR) + "/filament_preview_front.png", image);
  const Eigen::Vector3d centre(cs::testing::kToyCentre, cs::testing::kToyCentre, 0);
  const double h = cs::testing::kToyHalf;
  // The green disc (centre (-30, -40) on the front face): green in both panels, and in the
  // right one exactly the filament's colour, shaded.
  const cv::Point disc = project(front->camera, centre + Eigen::Vector3d(-30, -40, h)) + down;
  const cv::Vec3b left = image.at<cv::Vec3b>(disc), right = image.at<cv::Vec3b>(disc + across);
  EXPECT_GT(left[1], left[2]);  // green-ish texture (BGR)
  EXPECT_GT(left[1], left[0]);
  const auto& green = filaments[2].srgb;
  const double shade = static_cast<double>(right[1]) / green[1];
  EXPECT_GT(shade, 0.5);
  EXPECT_NEAR(right[2], green[0] * shade, 3.0);
  EXPECT_NEAR(right[0], green[2] * shade, 3.0);
  // Where the yellow dot is (too small to print): yellow texture, red filament.
  const cv::Point dot = project(front->camera, centre + Eigen::Vector3d(50, 50, h)) + down;
  EXPECT_GT(image.at<cv::Vec3b>(dot)[1], 120);          // yellow: much green
  EXPECT_LT(image.at<cv::Vec3b>(dot + across)[1], 60);  // red filament: little
  // One camera for both panels: the silhouettes agree.
  cv::Mat left_bg, right_bg, differ;
  cv::inRange(image(cv::Rect(0, front->panel_top, 400, 400)), view.background, view.background,
              left_bg);
  cv::inRange(image(cv::Rect(400, front->panel_top, 400, 400)), view.background, view.background,
              right_bg);
  cv::bitwise_xor(left_bg, right_bg, differ);
  EXPECT_GT(cv::countNonZero(255 - left_bg), 50000);  // the cube fills most of the panel
  EXPECT_LT(cv::countNonZero(differ), 800);           // anti-aliased edges only
  // The swatches show each filament.
  const auto& blue = filaments[1].srgb;
  EXPECT_EQ(image.at<cv::Vec3b>(front->panel_top + 400 + 30, 160 + 150),
            cv::Vec3b(blue[2], blue[1], blue[0]));

  const PipelineExpected<FilamentPreviewImage> turned =
      render_filament_preview(egl_renderer(), *toy_, painting, filaments, {});
  ASSERT_TRUE(turned.has_value()) << turned.error().message;
  cv::imwrite(std::string(CS_BINARY_DIR) + "/filament_preview.png", turned->image);
}

TEST_F(ToyQuantisation, PreviewWithoutARendererSaysSo) {
  const auto filaments = cs::testing::toy_filaments();
  const MmuPainting painting = paint_filaments(*toy_, filaments, *q_, {});
  const PipelineExpected<FilamentPreviewImage> r =
      render_filament_preview("no-such-renderer", *toy_, painting, filaments);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PipelineErrc::kUnavailable);
  EXPECT_NE(r.error().message.find("no mesh renderer 'no-such-renderer'"), std::string::npos)
      << r.error().message;
  // A painting of another mesh is refused, not drawn.
  MmuPainting short_painting = painting;
  short_painting.face_code.pop_back();
  const PipelineExpected<FilamentPreviewImage> bad =
      render_filament_preview(egl_renderer(), *toy_, short_painting, filaments);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, PipelineErrc::kInvalidInput);
  EXPECT_NE(bad.error().message.find("does not match"), std::string::npos) << bad.error().message;
}

TEST(MmuPainting, RandomCodesDecodeOrRefuse) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> digit(0, 15), length(1, 12);
  const char* hex = "0123456789ABCDEF";
  int decoded = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string code(static_cast<std::size_t>(length(rng)), '0');
    for (char& c : code) c = hex[digit(rng)];
    std::vector<PaintedPart> parts;
    if (!decode_mmu_segmentation(code, &parts)) continue;
    ++decoded;
    double covered = 0;
    for (const PaintedPart& part : parts) {
      const Eigen::Matrix3d& b = part.barycentric;
      covered += std::abs((b(1, 1) - b(0, 1)) * (b(2, 2) - b(0, 2)) -
                          (b(2, 1) - b(0, 1)) * (b(1, 2) - b(0, 2)));
      EXPECT_LE(part.state, 18);
    }
    EXPECT_NEAR(covered, 1.0, 1e-9) << code;
  }
  EXPECT_GT(decoded, 100);
}
