#include "pipeline/capture/paper_normalisation.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pipeline/capture/colour.h"

namespace cs::capture {

namespace {

int basis_size(int degree) { return (degree + 1) * (degree + 2) / 2; }

void basis(double u, double v, int degree, double* out) {
  int k = 0;
  for (int d = 0; d <= degree; ++d)
    for (int i = 0; i <= d; ++i) out[k++] = std::pow(u, d - i) * std::pow(v, i);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

PaperNormalisation normalise_against_paper(const cv::Mat& rectified,
                                           std::optional<PaperSize> template_paper,
                                           const PaperNormalisationOptions& o) {
  CV_Assert(rectified.type() == CV_8UC3 && !rectified.empty());
  PaperNormalisation result;
  const cv::Mat linear = srgb8_to_linear(rectified);
  const int W = linear.cols, H = linear.rows;

  // Markers are not paper; their black border gives the flare level.
  cv::Mat not_paper(linear.size(), CV_8U, cv::Scalar(0));
  cv::Vec3d black(0, 0, 0);
  if (template_paper && sheet_pixels(*template_paper) == linear.size()) {
    std::vector<double> ring[3];
    for (int c = 0; c < 4; ++c) {
      const auto corner = static_cast<SheetCorner>(c);
      cv::rectangle(not_paper, marker_rect(*template_paper, corner, 8), cv::Scalar(255),
                    cv::FILLED);
      const cv::Rect outer = marker_rect(*template_paper, corner, -5);
      const int cell = TemplateLayout{}.marker_pixels / 6;
      const cv::Rect inner = marker_rect(*template_paper, corner, -cell + 5);
      for (int y = outer.y; y < outer.y + outer.height; ++y)
        for (int x = outer.x; x < outer.x + outer.width; ++x) {
          if (inner.contains(cv::Point(x, y))) continue;
          const cv::Vec3f p = linear.at<cv::Vec3f>(y, x);
          for (int ch = 0; ch < 3; ++ch) ring[ch].push_back(p[ch]);
        }
    }
    for (int ch = 0; ch < 3; ++ch) black[ch] = median(ring[ch]);
  }

  // Fit on a shrunken copy.
  const double shrink = std::min(1.0, static_cast<double>(o.work_size) / W);
  cv::Mat small, small_mask;
  cv::resize(linear, small, cv::Size(), shrink, shrink, cv::INTER_AREA);
  cv::resize(not_paper, small_mask, small.size(), 0, 0, cv::INTER_NEAREST);
  const int n_basis = basis_size(o.degree);
  std::vector<cv::Vec<double, 3>> logs;
  std::vector<std::vector<double>> rows;
  std::vector<cv::Point> where;
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) {
      if (small_mask.at<uchar>(y, x)) continue;
      const cv::Vec3f p = small.at<cv::Vec3f>(y, x);
      cv::Vec<double, 3> l;
      for (int ch = 0; ch < 3; ++ch) l[ch] = std::log(std::max(1e-4, p[ch] - black[ch]));
      logs.push_back(l);
      std::vector<double> b(static_cast<size_t>(n_basis));
      const double u = 2.0 * (x + 0.5) / small.cols - 1.0, v = 2.0 * (y + 0.5) / small.rows - 1.0;
      basis(u, v, o.degree, b.data());
      rows.push_back(std::move(b));
      where.emplace_back(x, y);
    }
  const int n = static_cast<int>(logs.size());
  std::vector<char> use(static_cast<size_t>(n), 1);
  cv::Mat coeffs(n_basis, 3, CV_64F, cv::Scalar(0));
  for (int it = 0; it < o.iterations; ++it) {
    int m = 0;
    for (int i = 0; i < n; ++i) m += use[static_cast<size_t>(i)];
    if (m < 3 * n_basis) break;
    cv::Mat A(m, n_basis, CV_64F), B(m, 3, CV_64F);
    for (int i = 0, r = 0; i < n; ++i) {
      if (!use[static_cast<size_t>(i)]) continue;
      for (int k = 0; k < n_basis; ++k) A.at<double>(r, k) = rows[static_cast<size_t>(i)][k];
      for (int ch = 0; ch < 3; ++ch) B.at<double>(r, ch) = logs[static_cast<size_t>(i)][ch];
      ++r;
    }
    cv::solve(A, B, coeffs, cv::DECOMP_QR);
    // Upper envelope: the paper is the brightest thing on the sheet. Early passes keep what lies
    // above the fit; later ones what lies within the tolerance of it.
    const double tol = it < 3 ? 0.0 : o.tolerance;
    for (int i = 0; i < n; ++i) {
      double lo = 1e9, hi = -1e9;
      for (int ch = 0; ch < 3; ++ch) {
        double fit = 0;
        for (int k = 0; k < n_basis; ++k)
          fit += rows[static_cast<size_t>(i)][k] * coeffs.at<double>(k, ch);
        const double r = logs[static_cast<size_t>(i)][ch] - fit;
        lo = std::min(lo, r);
        hi = std::max(hi, r);
      }
      // Much brighter than the envelope (a highlight) is not paper either, once the fit has
      // climbed to the envelope.
      use[static_cast<size_t>(i)] = lo > -tol && (it < 3 || hi < 4 * o.tolerance + 0.2);
    }
  }
  int paper_count = 0;
  std::vector<double> paper_levels[3];
  for (int i = 0; i < n; ++i) {
    if (!use[static_cast<size_t>(i)]) continue;
    ++paper_count;
    const cv::Vec3f p = small.at<cv::Vec3f>(where[static_cast<size_t>(i)]);
    for (int ch = 0; ch < 3; ++ch) paper_levels[ch].push_back(p[ch]);
  }
  for (int ch = 0; ch < 3; ++ch) result.paper_linear[ch] = median(paper_levels[ch]);
  result.black_linear = black;
  result.paper_fraction = n > 0 ? static_cast<double>(paper_count) / n : 0;

  // Apply at full resolution: R = (I - f) / exp(fit), with the powers of u and v tabulated.
  const int deg = o.degree;
  std::vector<double> upow(static_cast<size_t>(W * (deg + 1))), vpow(static_cast<size_t>(deg + 1));
  for (int x = 0; x < W; ++x) {
    const double u = 2.0 * (x + 0.5) / W - 1.0;
    double p = 1;
    for (int d = 0; d <= deg; ++d, p *= u) upow[static_cast<size_t>(x * (deg + 1) + d)] = p;
  }
  cv::Mat out_linear(linear.size(), CV_32FC3);
  double lum_min = 1e9, lum_max = -1e9;
  std::vector<double> row_coeff(static_cast<size_t>((deg + 1) * 3));
  for (int y = 0; y < H; ++y) {
    const double v = 2.0 * (y + 0.5) / H - 1.0;
    double p = 1;
    for (int d = 0; d <= deg; ++d, p *= v) vpow[static_cast<size_t>(d)] = p;
    // Collapse the v terms: fit_c(u) = sum_j row_coeff[j][c] u^j.
    std::fill(row_coeff.begin(), row_coeff.end(), 0.0);
    int k = 0;
    for (int d = 0; d <= deg; ++d)
      for (int i = 0; i <= d; ++i, ++k)
        for (int ch = 0; ch < 3; ++ch)
          row_coeff[static_cast<size_t>((d - i) * 3 + ch)] +=
              coeffs.at<double>(k, ch) * vpow[static_cast<size_t>(i)];
    const auto* src = linear.ptr<cv::Vec3f>(y);
    auto* dst = out_linear.ptr<cv::Vec3f>(y);
    for (int x = 0; x < W; ++x) {
      double lum = 0;
      for (int ch = 0; ch < 3; ++ch) {
        double fit = 0;
        for (int j = 0; j <= deg; ++j)
          fit += row_coeff[static_cast<size_t>(j * 3 + ch)] *
                 upow[static_cast<size_t>(x * (deg + 1) + j)];
        const double g = std::exp(std::clamp(fit, -12.0, 2.0));
        dst[x][ch] = static_cast<float>((src[x][ch] - black[ch]) / g);
        lum += (ch == 1 ? 0.7152 : ch == 2 ? 0.2126 : 0.0722) * (g + black[ch]);
      }
      if ((x % 16) == 0 && (y % 16) == 0) {
        lum_min = std::min(lum_min, lum);
        lum_max = std::max(lum_max, lum);
      }
    }
  }
  result.illumination_ratio = lum_max > 0 ? lum_min / lum_max : 0;
  result.image = linear_to_srgb8(out_linear);
  return result;
}

}  // namespace cs::capture
