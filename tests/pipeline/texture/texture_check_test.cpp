// The pig example textured end to end (modelling, texturing, atlas), rendered from the drawing's
// view and from novel views with a small z-buffer rasteriser, written as PNGs for a person to
// look at (build/texture_check/), and checked: from the drawing's view, the textured parts
// reproduce the drawing.
#include "pipeline/build_creature.h"
#include "pipeline/io/annotations.h"
#include "pipeline/io/image_io.h"
#include "pipeline/texture/texture_atlas.h"
#include "pipeline/texture/texture_part.h"
#include "tests/pipeline/texture/texture_test_parts.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <limits>

namespace cs {
namespace {

namespace fs = std::filesystem;

cv::Vec3b sample_nearest(const cv::Mat& tex, const Eigen::Vector2d& uv) {
  const int c = std::clamp(static_cast<int>(uv.x() * tex.cols), 0, tex.cols - 1);
  const int r = std::clamp(static_cast<int>((1 - uv.y()) * tex.rows), 0, tex.rows - 1);
  return tex.at<cv::Vec3b>(r, c);
}

// Orthographic render along -Z after turning the mesh by yaw_deg about the vertical axis through
// `pivot`; texels by nearest lookup, flat Lambert shading, ill-textured faces tinted red.
// coverage (CV_32S) gets the face index per pixel, -1 for none.
cv::Mat render(const TexturedMesh& t, const Eigen::Vector3d& pivot, double yaw_deg, int W, int H,
               cv::Mat* coverage = nullptr, bool shade = true) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::MatrixX3d V =
      ((t.mesh.V.rowwise() - pivot.transpose()) * R.transpose()).rowwise() + pivot.transpose();
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat depth(H, W, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  cv::Mat owner(H, W, CV_32S, cv::Scalar(-1));
  for (int f = 0; f < t.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(t.mesh.F(f, 0)), b = V.row(t.mesh.F(f, 1)),
                          c = V.row(t.mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.z() <= 0) continue;
    const double light =
        shade ? 0.35 + 0.65 * n.normalized().dot(Eigen::Vector3d(0.3, 0.4, 0.87).normalized())
              : 1.0;
    const double area2 = n.z();
    const int c0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int c1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int r0 = std::max(0, static_cast<int>(std::floor(H - std::max({a.y(), b.y(), c.y()}))));
    const int r1 =
        std::min(H - 1, static_cast<int>(std::ceil(H - std::min({a.y(), b.y(), c.y()}))));
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col) {
        const double x = col + 0.5, y = H - row - 0.5;
        const double wa = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area2;
        const double wb = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area2;
        const double wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * a.z() + wb * b.z() + wc * c.z();
        if (z <= depth.at<double>(row, col)) continue;
        depth.at<double>(row, col) = z;
        owner.at<int>(row, col) = f;
        const Eigen::Vector2d uv = wa * t.uv.row(t.face_uv(f, 0)).transpose() +
                                   wb * t.uv.row(t.face_uv(f, 1)).transpose() +
                                   wc * t.uv.row(t.face_uv(f, 2)).transpose();
        cv::Vec3d colour = cv::Vec3d(sample_nearest(t.texture, uv)) * light;
        if (!t.ill_textured.empty() && t.ill_textured[static_cast<size_t>(f)])
          colour = 0.5 * colour + cv::Vec3d(0, 0, 127);
        img.at<cv::Vec3b>(row, col) =
            cv::Vec3b(cv::saturate_cast<uchar>(colour[0]), cv::saturate_cast<uchar>(colour[1]),
                      cv::saturate_cast<uchar>(colour[2]));
      }
  }
  if (coverage) *coverage = owner;
  return img;
}

TEST(TextureCheck, ThePigsTexturedPartsReproduceTheDrawingFromItsView) {
  const fs::path dir = fs::path(CS_SOURCE_DIR) / "examples" / "pig";
  const DrawingImage drawing = load_drawing(dir / "drawing.png");
  ASSERT_TRUE(drawing.ok()) << drawing.error;
  const AnnotationLoadResult loaded = load_annotations(dir / "annotations.json");
  ASSERT_TRUE(loaded.ok());
  const CreatureBuild built = build_creature(*loaded.annotations);
  ASSERT_TRUE(built.ok()) << built.error;
  const int W = drawing.pixels.cols, H = drawing.pixels.rows;
  const auto textured = texture_parts(built.parts, W, H);

  std::vector<const TriMesh*> meshes;
  int total_faces = 0;
  for (size_t i = 0; i < built.parts.size(); ++i) {
    ASSERT_TRUE(textured[i].ok()) << textured[i].error;
    meshes.push_back(&built.parts[i].mesh);
    total_faces += static_cast<int>(built.parts[i].mesh.F.rows());
  }
  const TriMesh all = testing::concatenate(meshes);
  Eigen::MatrixX2d corners(3 * total_faces, 2);
  std::vector<std::uint8_t> ill;
  int f0 = 0;
  for (size_t i = 0; i < built.parts.size(); ++i) {
    corners.middleRows(3 * f0, textured[i].corner_coords.rows()) = textured[i].corner_coords;
    ill.insert(ill.end(), textured[i].ill_textured.begin(), textured[i].ill_textured.end());
    f0 += static_cast<int>(built.parts[i].mesh.F.rows());
  }
  const TextureAtlas atlas = pack_texture_atlas_corners(all, corners, ill, drawing.pixels);
  ASSERT_TRUE(atlas.ok()) << atlas.error;
  EXPECT_EQ(atlas.layout.density, 1.0);

  // From the drawing's view, unshaded: where a well-textured face is seen, the render shows the
  // drawing's colour up to the harmonic map's displacement.
  cv::Mat coverage;
  const Eigen::Vector3d pivot = all.V.colwise().mean().transpose();
  const cv::Mat front = render(atlas.textured, pivot, 0, W, H, &coverage, false);
  cv::Mat bgr;
  if (drawing.pixels.channels() == 4)
    cv::cvtColor(drawing.pixels, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = drawing.pixels;
  double diff = 0;
  int pixels = 0;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const int f = coverage.at<int>(r, c);
      if (f < 0 || ill[static_cast<size_t>(f)]) continue;
      diff += cv::norm(cv::Vec3d(front.at<cv::Vec3b>(r, c)) - cv::Vec3d(bgr.at<cv::Vec3b>(r, c)),
                       cv::NORM_L1) /
              3;
      ++pixels;
    }
  ASSERT_GT(pixels, 1000);
  const double mean_diff = diff / pixels;
  EXPECT_LT(mean_diff, 12.0);
  RecordProperty("mean_abs_diff_levels", std::to_string(mean_diff));

  const fs::path out = fs::path(CS_BINARY_DIR) / "texture_check";
  fs::create_directories(out);
  cv::Mat uvcheck = atlas.textured.texture.clone();
  const auto& T = atlas.textured;
  for (int f = 0; f < T.mesh.F.rows(); ++f) {
    std::vector<cv::Point> p;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d uv = T.uv.row(T.face_uv(f, k));
      p.emplace_back(static_cast<int>(uv.x() * uvcheck.cols),
                     static_cast<int>((1 - uv.y()) * uvcheck.rows));
    }
    if (ill[static_cast<size_t>(f)]) continue;
    cv::polylines(uvcheck, p, true, cv::Scalar(40, 160, 40), 1, cv::LINE_AA);
  }
  cv::rectangle(uvcheck, atlas.layout.reserved, cv::Scalar(0, 0, 255), 2);
  cv::imwrite((out / "pig_atlas.png").string(), atlas.textured.texture);
  cv::imwrite((out / "pig_atlas_uv.png").string(), uvcheck);
  cv::Mat views;
  cv::hconcat(std::vector<cv::Mat>{render(T, pivot, 0, W, H), render(T, pivot, 50, W, H),
                                   render(T, pivot, -50, W, H)},
              views);
  cv::imwrite((out / "pig_views.png").string(), views);
  std::cout << "pig: " << built.parts.size() << " parts, " << total_faces << " faces, atlas "
            << T.texture.cols << "x" << T.texture.rows << ", density " << atlas.layout.density
            << ", ill " << std::count(ill.begin(), ill.end(), 1) << " faces, reserved "
            << atlas.layout.reserved << ", mean diff " << mean_diff << " -> " << out << "\n";
}

TEST(TextureCheck, ACheckeredSphereSeenFromTheSide) {
  // A 10-px checker drawing on a sphere part at 40 degrees: from the side, the harmonic map keeps
  // the checks near the outline from smearing into streaks (written for a person to judge).
  const auto part = testing::sphere_part({200, 200, 0}, 150, 40, 64, 128, 0.02);
  const TexturedPart t =
      texture_part(part.mesh, part.plane, part.mirror, part.constraints, 400, 400);
  ASSERT_TRUE(t.ok()) << t.error;
  cv::Mat checker(400, 400, CV_8UC3);
  for (int r = 0; r < 400; ++r)
    for (int c = 0; c < 400; ++c)
      checker.at<cv::Vec3b>(r, c) =
          ((r / 10 + c / 10) % 2) ? cv::Vec3b(230, 200, 60) : cv::Vec3b(40, 60, 200);
  const TextureAtlas atlas =
      pack_texture_atlas_corners(part.mesh, t.corner_coords, t.ill_textured, checker);
  ASSERT_TRUE(atlas.ok()) << atlas.error;
  // The projection instead of the harmonic map, for comparison.
  Eigen::MatrixX2d projected(3 * part.mesh.F.rows(), 2);
  for (int f = 0; f < part.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      projected.row(3 * f + k) = part.mesh.V.row(part.mesh.F(f, k)).head<2>();
  const TextureAtlas flat = pack_texture_atlas_corners(part.mesh, projected, {}, checker);
  ASSERT_TRUE(flat.ok());
  const Eigen::Vector3d pivot(200, 200, 0);
  cv::Mat views;
  cv::hconcat(std::vector<cv::Mat>{render(atlas.textured, pivot, 0, 400, 400),
                                   render(atlas.textured, pivot, 70, 400, 400),
                                   render(flat.textured, pivot, 70, 400, 400)},
              views);
  const fs::path out = fs::path(CS_BINARY_DIR) / "texture_check";
  fs::create_directories(out);
  cv::imwrite((out / "sphere_views.png").string(), views);
  EXPECT_GT(t.mirroring.visible_area_positive, t.mirroring.visible_area_negative);
}

}  // namespace
}  // namespace cs
