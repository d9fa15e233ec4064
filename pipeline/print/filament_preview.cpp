#include "pipeline/print/filament_preview.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs {
namespace {

// The state of the painted part of a face that contains barycentric point b.
int state_at(const std::vector<PaintedPart>& parts, const Eigen::Vector3d& b) {
  for (const PaintedPart& part : parts) {
    // Solve b = sum_i w_i * corner_i for w (the part's own barycentrics).
    const Eigen::Matrix3d corners = part.barycentric.transpose();  // columns: corners
    const Eigen::Vector3d w = corners.colPivHouseholderQr().solve(b);
    if (w.minCoeff() >= -1e-6) return part.state;
  }
  return parts.empty() ? 0 : parts.front().state;
}

}  // namespace

cv::Mat render_filament_preview(const TexturedMesh& mesh, const MmuPainting& painting,
                                const std::vector<Filament>& filaments,
                                const FilamentPreviewOptions& options) {
  const int s = options.panel_px, swatch_h = 40;
  cv::Mat image(s + swatch_h, 2 * s, CV_8UC3, cv::Scalar(245, 245, 245));
  const int nf = mesh.num_faces();
  if (nf == 0 || static_cast<int>(painting.face_code.size()) != nf || mesh.texture.empty())
    return image;
  const double yaw = options.yaw_deg * M_PI / 180, pitch = options.pitch_deg * M_PI / 180;
  const Eigen::Matrix3d view = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  Eigen::MatrixX3d P = mesh.mesh.V * view.transpose();  // view frame: x right, y up, z to eye
  const Eigen::RowVector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  if (!(extent > 0)) return image;
  const double scale = 0.9 * s / extent;
  const Eigen::RowVector3d mid = (lo + hi) / 2;
  auto to_px = [&](const Eigen::RowVector3d& p) {
    return Eigen::Vector3d(s / 2.0 + (p.x() - mid.x()) * scale, s / 2.0 - (p.y() - mid.y()) * scale,
                           p.z());
  };
  cv::Mat depth(s, s, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  cv::Mat face_id(s, s, CV_32S, cv::Scalar(-1));
  cv::Mat bary(s, s, CV_64FC3, cv::Scalar(0, 0, 0));
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = to_px(P.row(mesh.mesh.F(f, 0))), b = to_px(P.row(mesh.mesh.F(f, 1))),
                          c = to_px(P.row(mesh.mesh.F(f, 2)));
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (area >= 0) continue;  // facing away (screen y points down, so front faces are < 0)
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(s - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(s - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / area;
        const double w1 = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        if (z <= depth.at<double>(y, x)) continue;
        depth.at<double>(y, x) = z;
        face_id.at<int>(y, x) = f;
        bary.at<cv::Vec3d>(y, x) = cv::Vec3d(w0, w1, w2);
      }
  }
  const Eigen::MatrixX3d normals = face_normals(mesh.mesh.V, mesh.mesh.F) * view.transpose();
  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.6, 1.0).normalized();
  std::vector<std::vector<PaintedPart>> decoded(nf);
  std::vector<char> done(nf, 0);
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      const int f = face_id.at<int>(y, x);
      if (f < 0) continue;
      const cv::Vec3d w = bary.at<cv::Vec3d>(y, x);
      const double shade = 0.35 + 0.65 * std::max(0.0, normals.row(f).dot(light));
      // Full colour: the texture under the pixel.
      const Eigen::Vector2d uv = w[0] * mesh.uv.row(mesh.face_uv(f, 0)).transpose() +
                                 w[1] * mesh.uv.row(mesh.face_uv(f, 1)).transpose() +
                                 w[2] * mesh.uv.row(mesh.face_uv(f, 2)).transpose();
      const int col =
          std::clamp(static_cast<int>(uv.x() * mesh.texture.cols), 0, mesh.texture.cols - 1);
      const int row =
          std::clamp(static_cast<int>((1 - uv.y()) * mesh.texture.rows), 0, mesh.texture.rows - 1);
      const cv::Vec3b t = mesh.texture.at<cv::Vec3b>(row, col);
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(t[0] * shade), cv::saturate_cast<uchar>(t[1] * shade),
                    cv::saturate_cast<uchar>(t[2] * shade));
      // Filament colour: the painted part under the pixel.
      if (!done[f]) {
        decode_mmu_segmentation(painting.face_code[f], &decoded[f]);
        done[f] = 1;
      }
      const int state = state_at(decoded[f], Eigen::Vector3d(w[0], w[1], w[2]));
      const int k = std::clamp(state - 1, 0, static_cast<int>(filaments.size()) - 1);
      const auto& rgb = filaments[k].srgb;
      image.at<cv::Vec3b>(y, s + x) = cv::Vec3b(cv::saturate_cast<uchar>(rgb[2] * shade),
                                                cv::saturate_cast<uchar>(rgb[1] * shade),
                                                cv::saturate_cast<uchar>(rgb[0] * shade));
    }
  cv::putText(image, "full colour", {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {60, 60, 60}, 1,
              cv::LINE_AA);
  cv::putText(image, "filaments", {s + 10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {60, 60, 60}, 1,
              cv::LINE_AA);
  cv::line(image, {s, 0}, {s, s}, {200, 200, 200});
  const int w = 2 * s / std::max<int>(1, static_cast<int>(filaments.size()));
  for (std::size_t k = 0; k < filaments.size(); ++k) {
    const auto& rgb = filaments[k].srgb;
    const cv::Rect r(static_cast<int>(k) * w + 4, s + 4, w - 8, swatch_h - 8);
    cv::rectangle(image, r, cv::Scalar(rgb[2], rgb[1], rgb[0]), cv::FILLED);
    const double luma = 0.3 * rgb[0] + 0.59 * rgb[1] + 0.11 * rgb[2];
    cv::putText(image, "T" + std::to_string(k) + " " + filaments[k].name, {r.x + 6, r.y + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.5,
                luma > 128 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return image;
}

}  // namespace cs
