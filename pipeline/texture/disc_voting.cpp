#include "pipeline/texture/disc_voting.h"

#include "pipeline/texture/disc_features.h"

#include <algorithm>
#include <cmath>

namespace cs {

namespace {

// Calls fn(x, y, b0, b1, b2) for texel centres (x + 0.5, y + 0.5) inside the triangle a, b, c
// (continuous texel coordinates), clipped to [x_lo, x_hi) x [y_lo, y_hi).
template <typename Fn>
void rasterise(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
               int x_lo, int y_lo, int x_hi, int y_hi, Fn&& fn) {
  const float det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (std::abs(det) < 1e-12f) return;
  const int x0 =
      std::max(x_lo, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}) - 0.5f)));
  const int x1 =
      std::min(x_hi - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}) - 0.5f)));
  const int y0 =
      std::max(y_lo, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}) - 0.5f)));
  const int y1 =
      std::min(y_hi - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}) - 0.5f)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const float px = static_cast<float>(x) + 0.5f - a.x(),
                  py = static_cast<float>(y) + 0.5f - a.y();
      const float b1 = (px * (c.y() - a.y()) - py * (c.x() - a.x())) / det;
      const float b2 = ((b.x() - a.x()) * py - (b.y() - a.y()) * px) / det;
      const float b0 = 1.0f - b1 - b2;
      if (b0 < -1e-6f || b1 < -1e-6f || b2 < -1e-6f) continue;
      fn(x, y, b0, b1, b2);
    }
  }
}

Eigen::Vector2f texel_of(const TexturedMesh& mesh, int uv_row, int width, int height) {
  return {static_cast<float>(mesh.uv(uv_row, 0) * width),
          static_cast<float>((1.0 - mesh.uv(uv_row, 1)) * height)};
}

}  // namespace

bool CpuDiscVoter::vote(const VotingProblem& problem, VoteResult& result, std::string* error) {
  if (!problem.mesh || problem.lab.type() != CV_32FC3 || !problem.target_faces ||
      problem.roi.area() <= 0) {
    if (error) *error = "cpu voting: incomplete problem";
    return false;
  }
  const TexturedMesh& mesh = *problem.mesh;
  const int W = problem.lab.cols, H = problem.lab.rows;
  const cv::Rect roi = problem.roi;
  cv::Mat sum_c(roi.size(), CV_32FC3, cv::Scalar::all(0)), sum_gx = sum_c.clone(),
                                                           sum_gy = sum_c.clone();
  cv::Mat sum_w(roi.size(), CV_32F, cv::Scalar(0));
  const float h = 1.0f / problem.texels_per_unit;  // intermediate pixel size, local units
  const float inv_two_sigma2 = 1.0f / (2.0f * problem.sigma * problem.sigma);

  // Intermediate image: premultiplied colour and weight, in the turned GPC of the source disc.
  cv::Mat inter_c, inter_w;
  for (const VoteDisc& vd : problem.discs) {
    const GeodesicDisc& src = *vd.source;
    const GeodesicDisc& dst = *vd.target;
    const float radius = static_cast<float>(dst.radius);
    const int size = static_cast<int>(std::ceil(2 * radius / h)) + 2;
    const float origin = -0.5f * static_cast<float>(size) * h;  // local coordinate of pixel edge 0
    // Target texels read within the radius, their +x/+y taps and bilinear footprint a few pixels
    // out.
    const float reach2 = (radius + 4 * h) * (radius + 4 * h);
    inter_c.create(size, size, CV_32FC3);
    inter_c.setTo(cv::Scalar::all(0));
    inter_w.create(size, size, CV_32F);
    inter_w.setTo(cv::Scalar(0));
    // Turn D(q)'s coordinates by -alpha so that target coordinates address it directly.
    const float ca = std::cos(vd.rotation), sa = std::sin(vd.rotation);
    std::vector<Eigen::Vector2f> turned(src.coords.size());
    for (size_t i = 0; i < src.coords.size(); ++i) {
      const Eigen::Vector2f x = src.coords[i];
      turned[i] = (Eigen::Vector2f(ca * x.x() + sa * x.y(), -sa * x.x() + ca * x.y()) -
                   Eigen::Vector2f(origin, origin)) /
                  h;
    }
    for (size_t fi = 0; fi < src.faces.size(); ++fi) {
      const Eigen::Vector3i& f = src.faces[fi];
      const int face = src.face_ids[fi];
      const Eigen::Vector2f t0 = texel_of(mesh, mesh.face_uv(face, 0), W, H);
      const Eigen::Vector2f t1 = texel_of(mesh, mesh.face_uv(face, 1), W, H);
      const Eigen::Vector2f t2 = texel_of(mesh, mesh.face_uv(face, 2), W, H);
      rasterise(turned[f[0]], turned[f[1]], turned[f[2]], 0, 0, size, size,
                [&](int x, int y, float b0, float b1, float b2) {
                  const float lx = origin + (static_cast<float>(x) + 0.5f) * h;
                  const float ly = origin + (static_cast<float>(y) + 0.5f) * h;
                  if (lx * lx + ly * ly > reach2) return;  // never read: outside the disc
                  const Eigen::Vector2f t = b0 * t0 + b1 * t1 + b2 * t2;
                  const Eigen::Vector3f c = bilinear_lab(problem.lab, t.x(), t.y());
                  const float w = std::exp(-(lx * lx + ly * ly) * inv_two_sigma2);
                  inter_c.at<cv::Vec3f>(y, x) = cv::Vec3f(c[0] * w, c[1] * w, c[2] * w);
                  inter_w.at<float>(y, x) = w;
                });
    }
    // Sample the intermediate image at local coordinates: (premultiplied colour, weight).
    auto sample = [&](const Eigen::Vector2f& local, Eigen::Vector3f& colour, float& weight) {
      const float x = (local.x() - origin) / h - 0.5f, y = (local.y() - origin) / h - 0.5f;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      colour.setZero();
      weight = 0;
      if (x0 < 0 || y0 < 0 || x0 + 1 >= size || y0 + 1 >= size) return;
      const float tx = x - static_cast<float>(x0), ty = y - static_cast<float>(y0);
      const float wts[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
      const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
      for (int i = 0; i < 4; ++i) {
        const cv::Vec3f& c = inter_c.at<cv::Vec3f>(ys[i], xs[i]);
        colour += wts[i] * Eigen::Vector3f(c[0], c[1], c[2]);
        weight += wts[i] * inter_w.at<float>(ys[i], xs[i]);
      }
    };
    // Map it onto the target texels through D(p)'s coordinates.
    for (size_t fi = 0; fi < dst.faces.size(); ++fi) {
      const int face = dst.face_ids[fi];
      if (!(*problem.target_faces)[static_cast<size_t>(face)]) continue;
      const Eigen::Vector3i& f = dst.faces[fi];
      const Eigen::Vector2f t0 =
          texel_of(mesh, mesh.face_uv(face, 0), W, H) - Eigen::Vector2f(roi.x, roi.y);
      const Eigen::Vector2f t1 =
          texel_of(mesh, mesh.face_uv(face, 1), W, H) - Eigen::Vector2f(roi.x, roi.y);
      const Eigen::Vector2f t2 =
          texel_of(mesh, mesh.face_uv(face, 2), W, H) - Eigen::Vector2f(roi.x, roi.y);
      const Eigen::Vector2f x0 = dst.coords[f[0]], x1 = dst.coords[f[1]], x2 = dst.coords[f[2]];
      // Affine map texel -> local coordinates on this face: its derivatives give the gradient taps.
      const float det =
          (t1.x() - t0.x()) * (t2.y() - t0.y()) - (t2.x() - t0.x()) * (t1.y() - t0.y());
      if (std::abs(det) < 1e-12f) continue;
      const Eigen::Vector2f dx =
          ((x1 - x0) * (t2.y() - t0.y()) - (x2 - x0) * (t1.y() - t0.y())) / det;
      const Eigen::Vector2f dy =
          ((x2 - x0) * (t1.x() - t0.x()) - (x1 - x0) * (t2.x() - t0.x())) / det;
      rasterise(t0, t1, t2, 0, 0, roi.width, roi.height,
                [&](int x, int y, float b0, float b1, float b2) {
                  const Eigen::Vector2f local = b0 * x0 + b1 * x1 + b2 * x2;
                  if (local.norm() > radius) return;
                  Eigen::Vector3f c, cx, cy;
                  float w, wx, wy;
                  sample(local, c, w);
                  if (w < 1e-6f) return;
                  sample(local + dx, cx, wx);
                  sample(local + dy, cy, wy);
                  const Eigen::Vector3f colour = c / w;
                  const Eigen::Vector3f gx =
                      wx > 1e-6f ? Eigen::Vector3f(cx / wx - colour) : Eigen::Vector3f::Zero();
                  const Eigen::Vector3f gy =
                      wy > 1e-6f ? Eigen::Vector3f(cy / wy - colour) : Eigen::Vector3f::Zero();
                  cv::Vec3f& sc = sum_c.at<cv::Vec3f>(y, x);
                  cv::Vec3f& sx = sum_gx.at<cv::Vec3f>(y, x);
                  cv::Vec3f& sy = sum_gy.at<cv::Vec3f>(y, x);
                  for (int k = 0; k < 3; ++k) {
                    sc[k] += c[k];
                    sx[k] += w * gx[k];
                    sy[k] += w * gy[k];
                  }
                  sum_w.at<float>(y, x) += w;
                });
    }
  }
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const float w = sum_w.at<float>(y, x);
      if (w <= 0) continue;
      sum_c.at<cv::Vec3f>(y, x) /= w;
      sum_gx.at<cv::Vec3f>(y, x) /= w;
      sum_gy.at<cv::Vec3f>(y, x) /= w;
    }
  result.colour = sum_c;
  result.grad_x = sum_gx;
  result.grad_y = sum_gy;
  result.weight = sum_w;
  return true;
}

}  // namespace cs
