#include "pipeline/assembly/inner_distance_shape_context.h"

#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Signed distance of p from the line through a and b (positive on the left).
double side(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const double len = (b - a).norm();
  return len > 0 ? cross(b - a, p - a) / len : 0.0;
}

// Whether the segment joining polygon vertices i and j stays inside the polygon or on its
// boundary: it crosses no edge properly, and between the polygon vertices it touches it runs
// through the interior.
bool visible(const std::vector<Eigen::Vector2d>& poly, int i, int j, double eps) {
  const int n = static_cast<int>(poly.size());
  if ((i + 1) % n == j || (j + 1) % n == i) return true;
  const Eigen::Vector2d& p = poly[static_cast<size_t>(i)];
  const Eigen::Vector2d& q = poly[static_cast<size_t>(j)];
  const double len = (q - p).norm();
  if (len <= eps) return true;
  std::vector<double> touches{0.0, 1.0};
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = poly[static_cast<size_t>(k)];
    const Eigen::Vector2d& b = poly[static_cast<size_t>((k + 1) % n)];
    const double s1 = side(a, b, p), s2 = side(a, b, q);
    const double s3 = side(p, q, a), s4 = side(p, q, b);
    if (((s1 > eps && s2 < -eps) || (s1 < -eps && s2 > eps)) &&
        ((s3 > eps && s4 < -eps) || (s3 < -eps && s4 > eps)))
      return false;
    if (k != i && k != j && std::abs(s3) <= eps) {
      const double t = (a - p).dot(q - p) / (len * len);
      if (t > 0 && t < 1) touches.push_back(t);
    }
  }
  std::sort(touches.begin(), touches.end());
  for (size_t k = 0; k + 1 < touches.size(); ++k) {
    if (touches[k + 1] - touches[k] <= eps / len) continue;
    const double t = 0.5 * (touches[k] + touches[k + 1]);
    if (!polygon::contains(poly, p + t * (q - p))) return false;
  }
  return true;
}

}  // namespace

OutlineSamples sample_closed_outline(const std::vector<Eigen::Vector2d>& outline,
                                     const Eigen::Vector2d& start, int num_samples) {
  OutlineSamples out;
  std::vector<Eigen::Vector2d> poly = outline;
  if (poly.size() < 3 || num_samples < 3) return out;
  if (polygon::signed_area(poly) < 0) {
    std::reverse(poly.begin(), poly.end());
    out.reversed = true;
  }
  const size_t n = poly.size();
  std::vector<double> cumulative(n + 1, 0.0);
  for (size_t k = 0; k < n; ++k)
    cumulative[k + 1] = cumulative[k] + (poly[(k + 1) % n] - poly[k]).norm();
  out.perimeter = cumulative[n];
  if (out.perimeter <= 0) return out;

  // Arc length of the polyline point nearest `start`.
  double best = kInf, start_arc = 0;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d a = poly[k], d = poly[(k + 1) % n] - a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((start - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (a + t * d - start).squaredNorm();
    if (dist < best) {
      best = dist;
      start_arc = cumulative[k] + t * std::sqrt(len2);
    }
  }

  out.start_arc = start_arc;
  size_t seg = 0;
  for (int s = 0; s < num_samples; ++s) {
    const double frac = static_cast<double>(s) / num_samples;
    const double arc = std::fmod(start_arc + frac * out.perimeter, out.perimeter);
    seg = static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), arc) -
                              cumulative.begin());
    seg = std::min(std::max<size_t>(seg, 1), n) - 1;
    const double len = cumulative[seg + 1] - cumulative[seg];
    const double t = len > 0 ? (arc - cumulative[seg]) / len : 0.0;
    out.points.push_back(poly[seg] + t * (poly[(seg + 1) % n] - poly[seg]));
    out.arc.push_back(frac);
  }
  return out;
}

InnerDistances inner_distances(const std::vector<Eigen::Vector2d>& polygon) {
  const int n = static_cast<int>(polygon.size());
  InnerDistances out;
  out.distance = Eigen::MatrixXd::Constant(n, n, kInf);
  out.next = Eigen::MatrixXi::Constant(n, n, -1);
  if (n == 0) return out;
  Eigen::Vector2d lo = polygon[0], hi = polygon[0];
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double eps = 1e-9 * std::max(1.0, (hi - lo).norm());
  for (int i = 0; i < n; ++i) {
    out.distance(i, i) = 0;
    out.next(i, i) = i;
    for (int j = i + 1; j < n; ++j) {
      if (!visible(polygon, i, j, eps)) continue;
      const double d = (polygon[static_cast<size_t>(i)] - polygon[static_cast<size_t>(j)]).norm();
      out.distance(i, j) = out.distance(j, i) = d;
      out.next(i, j) = j;
      out.next(j, i) = i;
    }
  }
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i) {
      const double dik = out.distance(i, k);
      if (dik == kInf) continue;
      for (int j = 0; j < n; ++j) {
        const double via = dik + out.distance(k, j);
        if (via < out.distance(i, j)) {
          out.distance(i, j) = via;
          out.next(i, j) = out.next(i, k);
        }
      }
    }
  return out;
}

Eigen::MatrixXd inner_distance_shape_contexts(const std::vector<Eigen::Vector2d>& polygon,
                                              const InnerDistances& distances,
                                              const ShapeContextOptions& options) {
  const int n = static_cast<int>(polygon.size());
  const int nd = options.distance_bins, na = options.angle_bins;
  Eigen::MatrixXd hist = Eigen::MatrixXd::Zero(n, nd * na);
  double sum = 0;
  int count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j && std::isfinite(distances.distance(i, j))) {
        sum += distances.distance(i, j);
        ++count;
      }
  if (count == 0) return hist;
  const double mean = sum / count;
  const double log_lo = std::log(options.min_log_radius), log_hi = std::log(options.max_log_radius);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = polygon[static_cast<size_t>(i)];
    const Eigen::Vector2d tangent =
        (polygon[static_cast<size_t>((i + 1) % n)] - polygon[static_cast<size_t>((i + n - 1) % n)])
            .normalized();
    for (int j = 0; j < n; ++j) {
      const double d = distances.distance(i, j);
      const int first = distances.next(i, j);
      if (i == j || !std::isfinite(d) || first < 0) continue;
      // Soft (bilinear) votes between neighbouring bin centres: a point near a bin edge, where
      // rounding or a slight deformation decides, does not jump from one bin to the next.
      const double r = std::max(d / mean, 1e-12);
      const double xd = std::clamp((std::log(r) - log_lo) / (log_hi - log_lo) * nd - 0.5, 0.0,
                                   static_cast<double>(nd - 1));
      const Eigen::Vector2d step = polygon[static_cast<size_t>(first)] - p;
      double angle = std::atan2(cross(tangent, step), tangent.dot(step));
      if (angle < 0) angle += 2 * M_PI;
      const double xa = angle / (2 * M_PI) * na - 0.5;
      const int d0 = std::min(static_cast<int>(xd), nd - 1), d1 = std::min(d0 + 1, nd - 1);
      const double fd = xd - d0;
      const int a0 = static_cast<int>(std::floor(xa));
      const double fa = xa - a0;
      const int a0w = (a0 % na + na) % na, a1w = (a0 + 1 + na) % na;
      hist(i, d0 * na + a0w) += (1 - fd) * (1 - fa);
      hist(i, d0 * na + a1w) += (1 - fd) * fa;
      hist(i, d1 * na + a0w) += fd * (1 - fa);
      hist(i, d1 * na + a1w) += fd * fa;
    }
    const double total = hist.row(i).sum();
    if (total > 0) hist.row(i) /= total;
  }
  return hist;
}

Eigen::MatrixXd chi_square_costs(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd cost(a.rows(), b.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < b.rows(); ++j) {
      double c = 0;
      for (Eigen::Index k = 0; k < a.cols(); ++k) {
        const double s = a(i, k) + b(j, k);
        if (s > 0) c += (a(i, k) - b(j, k)) * (a(i, k) - b(j, k)) / s;
      }
      cost(i, j) = 0.5 * c;
    }
  return cost;
}

CyclicMatch match_cyclic_sequences(const Eigen::MatrixXd& cost,
                                   const std::vector<std::pair<int, int>>& anchors,
                                   const CyclicMatchOptions& options) {
  CyclicMatch out;
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  if (n == 0 || m == 0) {
    out.error = "empty sequence";
    return out;
  }
  if (anchors.empty() || anchors.front() != std::make_pair(0, 0)) {
    out.error = "the first anchor must be the junction pair (0, 0)";
    return out;
  }
  std::vector<std::pair<int, int>> stops = anchors;
  for (size_t k = 1; k < stops.size(); ++k) {
    const auto [i, j] = stops[k];
    if (i <= stops[k - 1].first || j <= stops[k - 1].second || i >= n || j >= m) {
      out.error = "key correspondences are not in the same cyclic order on both outlines";
      return out;
    }
  }
  stops.emplace_back(n, m);  // back to the junction

  const double penalty = options.stretch_penalty;
  auto c = [&](int i, int j) { return cost(i % n, j % m); };
  for (size_t seg = 0; seg + 1 < stops.size(); ++seg) {
    const auto [i0, j0] = stops[seg];
    const auto [i1, j1] = stops[seg + 1];
    const int rows = i1 - i0 + 1, cols = j1 - j0 + 1;
    const bool closing = seg + 2 == stops.size();
    Eigen::MatrixXd acc = Eigen::MatrixXd::Constant(rows, cols, kInf);
    Eigen::MatrixXi from = Eigen::MatrixXi::Constant(rows, cols, -1);
    acc(0, 0) = c(i0, j0);
    for (int a = 0; a < rows; ++a)
      for (int b = 0; b < cols; ++b) {
        if (a == 0 && b == 0) continue;
        // Back at the junction only together: (n, j) or (i, m) would wrap one index alone.
        if (closing && ((a == rows - 1) != (b == cols - 1))) continue;
        // Predecessors: 0 both advance (a match), 1 only a, 2 only b (a point matched again).
        const double steps[3] = {a > 0 && b > 0 ? acc(a - 1, b - 1) : kInf,
                                 a > 0 ? acc(a - 1, b) + penalty : kInf,
                                 b > 0 ? acc(a, b - 1) + penalty : kInf};
        const int arg = static_cast<int>(std::min_element(steps, steps + 3) - steps);
        const double best = steps[arg];
        acc(a, b) = best + c(i0 + a, j0 + b);
        from(a, b) = arg;
      }
    std::vector<std::pair<int, int>> path;
    for (int a = rows - 1, b = cols - 1;;) {
      path.emplace_back(i0 + a, j0 + b);
      if (a == 0 && b == 0) break;
      const int f = from(a, b);
      if (f != 2) --a;
      if (f != 1) --b;
    }
    std::reverse(path.begin(), path.end());
    // The segment's last pair is the next one's first; the very last is the junction again.
    path.pop_back();
    for (const auto& [i, j] : path) out.pairs.emplace_back(i % n, j % m);
    out.cost += acc(rows - 1, cols - 1) - c(i1, j1);
  }
  return out;
}

}  // namespace cs
