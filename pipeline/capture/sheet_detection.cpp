#include "pipeline/capture/sheet_detection.h"

#include "pipeline/capture/colour.h"

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <vector>

namespace cs::capture {

namespace {

struct MarkerHit {
  PaperSize paper;
  SheetCorner corner;
  std::array<cv::Point2f, 4> corners;
};

cv::Point2f apply(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

bool inside_frame(const std::array<cv::Point2f, 4>& corners, cv::Size size, double tol) {
  for (const auto& p : corners)
    if (p.x < -0.5 - tol || p.y < -0.5 - tol || p.x > size.width - 0.5 + tol ||
        p.y > size.height - 0.5 + tol)
      return false;
  return true;
}

std::array<cv::Point2f, 4> project_sheet(const cv::Matx33d& photo_to_sheet, PaperSize paper) {
  const cv::Matx33d inv = photo_to_sheet.inv();
  std::array<cv::Point2f, 4> out{};
  const auto sc = sheet_corners(paper);
  for (int i = 0; i < 4; ++i) out[i] = apply(inv, sc[i]);
  return out;
}

// Least-squares homography photo -> sheet from the markers of one paper size.
std::optional<cv::Matx33d> marker_homography(const std::vector<MarkerHit>& hits, PaperSize paper,
                                             double inlier_px, double* rms) {
  std::vector<cv::Point2f> src, dst;
  for (const auto& h : hits) {
    if (h.paper != paper) continue;
    const auto t = marker_corners(paper, h.corner);
    src.insert(src.end(), h.corners.begin(), h.corners.end());
    dst.insert(dst.end(), t.begin(), t.end());
  }
  if (src.size() < 4) return std::nullopt;
  cv::Mat h;
  if (src.size() == 4) {
    h = cv::getPerspectiveTransform(src, dst);
  } else {
    // RANSAC in sheet pixels drops a mis-detected corner; then least squares on the inliers.
    cv::Mat mask;
    h = cv::findHomography(src, dst, cv::RANSAC, inlier_px, mask, 2000, 0.999);
    if (h.empty()) return std::nullopt;
    std::vector<cv::Point2f> s2, d2;
    for (size_t i = 0; i < src.size(); ++i)
      if (mask.at<uchar>(static_cast<int>(i))) {
        s2.push_back(src[i]);
        d2.push_back(dst[i]);
      }
    if (s2.size() + 2 < src.size()) return std::nullopt;  // more than two bad corners
    h = cv::findHomography(s2, d2, 0);
    if (h.empty()) return std::nullopt;
  }
  const cv::Matx33d hm(h);
  if (rms) {
    // Residual in photo pixels: map the template corners back.
    const cv::Matx33d inv = hm.inv();
    double sum = 0;
    for (size_t i = 0; i < src.size(); ++i) {
      const cv::Point2f p = apply(inv, dst[i]);
      sum += (p.x - src[i].x) * (p.x - src[i].x) + (p.y - src[i].y) * (p.y - src[i].y);
    }
    *rms = std::sqrt(sum / static_cast<double>(src.size()));
  }
  return hm;
}

double bilinear(const cv::Mat& f, double x, double y) {
  x = std::clamp(x, 0.0, f.cols - 1.001);
  y = std::clamp(y, 0.0, f.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const float* r0 = f.ptr<float>(y0);
  const float* r1 = f.ptr<float>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
         ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

struct Line {
  cv::Point2d p, d;  // point and unit direction
};

std::optional<cv::Point2d> intersect(const Line& a, const Line& b) {
  const double den = a.d.x * b.d.y - a.d.y * b.d.x;
  if (std::abs(den) < 1e-6) return std::nullopt;
  const cv::Point2d w = b.p - a.p;
  const double t = (w.x * b.d.y - w.y * b.d.x) / den;
  return a.p + t * a.d;
}

Line fit_line(const std::vector<cv::Point2f>& pts) {
  cv::Vec4f l;
  cv::fitLine(pts, l, cv::DIST_HUBER, 0, 0.01, 0.01);
  return {cv::Point2d(l[2], l[3]), cv::Point2d(l[0], l[1])};
}

// Moves each side of a coarse quad onto the strongest step along its normal (bright inside to
// dark outside, or the reverse for a black marker on white). The steepest point of a blurred
// step is the true edge, so unlike corner detectors this is not biased by blur. `lines_found`
// counts the sides that had a clear edge.
// An edge point counts only where the bright side is at least `min_ratio` times the dark side
// (so a faint step against a light table is not taken for the paper's edge).
std::array<cv::Point2f, 4> refine_quad(const cv::Mat& gray_f, const std::array<cv::Point2f, 4>& q,
                                       double search_px, bool bright_inside, int* lines_found,
                                       double min_ratio = 1.6) {
  const double sign = bright_inside ? 1.0 : -1.0;
  cv::Point2d centre(0, 0);
  for (const auto& p : q) centre += cv::Point2d(p.x, p.y) * 0.25;
  std::array<std::optional<Line>, 4> lines;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a(q[k].x, q[k].y), b(q[(k + 1) % 4].x, q[(k + 1) % 4].y);
    const double len = cv::norm(b - a);
    if (len < 8) continue;
    const cv::Point2d d = (b - a) / len;
    cv::Point2d n(d.y, -d.x);
    if ((0.5 * (a + b) - centre).dot(n) < 0) n = -n;  // outward
    std::vector<cv::Point2f> edge;
    const int samples = 40;
    for (int i = 0; i < samples; ++i) {
      const double t = 0.12 + 0.76 * i / (samples - 1);
      const cv::Point2d p = a + t * len * d;
      const double step = 0.5;
      const int m = static_cast<int>(search_px / step);
      double best = 0;
      int best_j = 0;
      std::vector<double> deriv(2 * m + 1, 0.0);
      for (int j = -m; j <= m; ++j) {
        const cv::Point2d p1 = p + (j + 0.5) * step * n, p0 = p + (j - 0.5) * step * n;
        deriv[j + m] = sign * (bilinear(gray_f, p1.x, p1.y) - bilinear(gray_f, p0.x, p0.y));
        if (deriv[j + m] < best) {
          best = deriv[j + m];
          best_j = j;
        }
      }
      if (best > -4.0 * step || best_j == -m || best_j == m) continue;  // no clear step
      const double dm = deriv[best_j + m - 1], d0 = deriv[best_j + m], dp = deriv[best_j + m + 1];
      const double den = dm - 2 * d0 + dp;
      const double off = std::abs(den) > 1e-9 ? 0.5 * (dm - dp) / den : 0.0;
      const cv::Point2d e = p + (best_j + std::clamp(off, -0.5, 0.5)) * step * n;
      const cv::Point2d pin = e - 3.0 * n, pout = e + 3.0 * n;
      const double vin = bilinear(gray_f, pin.x, pin.y), vout = bilinear(gray_f, pout.x, pout.y);
      if (bright_inside ? vin < min_ratio * vout : vout < min_ratio * vin) continue;
      edge.emplace_back(static_cast<float>(e.x), static_cast<float>(e.y));
    }
    if (edge.size() < 10) continue;
    Line line = fit_line(edge);
    std::vector<cv::Point2f> kept;
    for (const auto& e : edge) {
      const cv::Point2d w = cv::Point2d(e.x, e.y) - line.p;
      if (std::abs(w.x * line.d.y - w.y * line.d.x) < 1.5) kept.push_back(e);
    }
    if (kept.size() >= 8) line = fit_line(kept);
    lines[k] = line;
  }
  if (lines_found) *lines_found = 0;
  for (const auto& l : lines)
    if (l && lines_found) ++*lines_found;
  std::array<cv::Point2f, 4> out = q;
  for (int k = 0; k < 4; ++k) {
    const auto& before = lines[(k + 3) % 4];
    const auto& after = lines[k];
    if (!before || !after) continue;
    const auto x = intersect(*before, *after);
    if (x && cv::norm(*x - cv::Point2d(q[k].x, q[k].y)) < 3 * search_px)
      out[k] = cv::Point2f(static_cast<float>(x->x), static_cast<float>(x->y));
  }
  return out;
}

// Clockwise (image y down) starting from the corner nearest the photo's top-left.
std::array<cv::Point2f, 4> order_clockwise(std::array<cv::Point2f, 4> q) {
  cv::Point2f c(0, 0);
  for (const auto& p : q) c += p * 0.25f;
  std::sort(q.begin(), q.end(), [&](const cv::Point2f& a, const cv::Point2f& b) {
    return std::atan2(a.y - c.y, a.x - c.x) < std::atan2(b.y - c.y, b.x - c.x);
  });
  int first = 0;
  for (int i = 1; i < 4; ++i)
    if (q[i].x + q[i].y < q[first].x + q[first].y) first = i;
  std::rotate(q.begin(), q.begin() + first, q.end());
  return q;
}

// Fits the four sides of a coarse quad to the contour points that run along them (a finger
// over a corner bends the contour there; those points are left out), then intersects them.
std::optional<std::array<cv::Point2f, 4>> fit_sides(const std::vector<cv::Point>& contour,
                                                    const std::array<cv::Point2f, 4>& coarse) {
  std::array<Line, 4> lines;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a(coarse[k]), b(coarse[(k + 1) % 4]);
    lines[k] = {a, (b - a) / std::max(1e-9, cv::norm(b - a))};
  }
  double diag = cv::norm(cv::Point2d(coarse[2] - coarse[0]));
  for (const double tol : {0.04 * diag, 6.0, 2.5, 1.5}) {
    std::array<std::vector<cv::Point2f>, 4> near;
    for (const auto& pt : contour) {
      const cv::Point2d p(pt);
      int best = -1;
      double best_d = tol;
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d w = p - lines[k].p;
        const double d = std::abs(w.x * lines[k].d.y - w.y * lines[k].d.x);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      if (best >= 0) near[best].emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
    for (int k = 0; k < 4; ++k) {
      if (near[k].size() < 20) return std::nullopt;
      lines[k] = fit_line(near[k]);
    }
  }
  std::array<cv::Point2f, 4> out{};
  for (int k = 0; k < 4; ++k) {
    const auto x = intersect(lines[(k + 3) % 4], lines[k]);
    if (!x) return std::nullopt;
    out[k] = cv::Point2f(static_cast<float>(x->x), static_cast<float>(x->y));
  }
  return out;
}

std::vector<MarkerHit> find_markers(const cv::Mat& gray, const cv::Mat& gray_f,
                                    const SheetDetectionOptions& o) {
  const int longest = std::max(gray.cols, gray.rows);
  const double s = std::min(1.0, static_cast<double>(o.marker_work_size) / longest);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod =
      s < 1.0 ? cv::aruco::CORNER_REFINE_NONE : cv::aruco::CORNER_REFINE_SUBPIX;
  cv::Mat work = gray;
  if (s < 1.0) cv::resize(gray, work, cv::Size(), s, s, cv::INTER_AREA);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(work, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50),
                           corners, ids, params);
  std::vector<MarkerHit> hits;
  std::map<int, bool> seen;
  for (size_t i = 0; i < ids.size(); ++i) {
    const auto role = marker_role(ids[i]);
    if (!role || seen[ids[i]] || corners[i].size() != 4) continue;  // a repeated id is ambiguous
    seen[ids[i]] = true;
    std::vector<cv::Point2f> pts = corners[i];
    if (s < 1.0) {
      for (auto& p : pts) p = cv::Point2f((p.x + 0.5f) / s - 0.5f, (p.y + 0.5f) / s - 0.5f);
      const int win = std::max(3, static_cast<int>(std::lround(2.0 / s)));
      cv::cornerSubPix(gray, pts, cv::Size(win, win), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 40, 0.01));
    }
    MarkerHit hit{role->first, role->second, {}};
    std::copy(pts.begin(), pts.end(), hit.corners.begin());
    // Corner detectors pull the corners of a blurred square inwards; its edges don't move.
    double side = 0;
    for (int k = 0; k < 4; ++k) side += 0.25 * cv::norm(hit.corners[(k + 1) % 4] - hit.corners[k]);
    int lines = 0;
    const auto refined =
        refine_quad(gray_f, hit.corners, std::max(1.5, 0.07 * side), false, &lines);
    if (lines == 4) hit.corners = refined;
    hits.push_back(hit);
  }
  return hits;
}

// Width / height of the rectangle whose image is the quad c (TL, TR, BR, BL), undoing the
// perspective as in Zhang and He, "Whiteboard scanning and image enhancement" (2007): the focal
// length is estimated from the quad itself (principal point at the photo centre), and taken as
// the photo's longer side where the quad is too close to a parallelogram to tell.
double rectified_aspect(const std::array<cv::Point2f, 4>& c, cv::Size photo) {
  const double u0 = (photo.width - 1) / 2.0, v0 = (photo.height - 1) / 2.0;
  auto h = [&](const cv::Point2f& p) { return cv::Vec3d(p.x - u0, p.y - v0, 1.0); };
  const cv::Vec3d m1 = h(c[0]), m2 = h(c[1]), m3 = h(c[3]), m4 = h(c[2]);
  const double k2 = m1.cross(m4).dot(m3) / m2.cross(m4).dot(m3);
  const double k3 = m1.cross(m4).dot(m2) / m3.cross(m4).dot(m2);
  const cv::Vec3d n2 = k2 * m2 - m1, n3 = k3 * m3 - m1;
  const double longest = std::max(photo.width, photo.height);
  double f2 = longest * longest;
  if (std::abs(n2[2] * n3[2]) > 1e-9) {
    const double est = -(n2[0] * n3[0] + n2[1] * n3[1]) / (n2[2] * n3[2]);
    if (est > 0.09 * longest * longest && est < 25.0 * longest * longest) f2 = est;
  }
  const double w2 = (n2[0] * n2[0] + n2[1] * n2[1]) / f2 + n2[2] * n2[2];
  const double h2 = (n3[0] * n3[0] + n3[1] * n3[1]) / f2 + n3[2] * n3[2];
  if (!(w2 > 0) || !(h2 > 0) || !std::isfinite(w2 / h2)) {
    return (cv::norm(c[1] - c[0]) + cv::norm(c[2] - c[3])) /
           (cv::norm(c[3] - c[0]) + cv::norm(c[2] - c[1]));
  }
  return std::sqrt(w2 / h2);
}

struct QuadResult {
  SheetStatus status = SheetStatus::kNoSheet;
  std::array<cv::Point2f, 4> corners{};
  std::string detail;
};

// whiteness: the darkest channel of each pixel (paper is bright in all three, skin and wood are
// not); gray_f: the blurred gray photo for edge refinement.
QuadResult find_paper_quad(const cv::Mat& whiteness, const cv::Mat& gray_f,
                           const SheetDetectionOptions& o) {
  const cv::Mat& gray = whiteness;
  QuadResult r;
  const int longest = std::max(gray.cols, gray.rows);
  const double f = std::min(1.0, static_cast<double>(o.quad_work_size) / longest);
  cv::Mat small;
  if (f < 1.0)
    cv::resize(gray, small, cv::Size(), f, f, cv::INTER_AREA);
  else
    small = gray.clone();
  cv::GaussianBlur(small, small, cv::Size(5, 5), 0);
  cv::Mat bin;
  cv::threshold(small, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::morphologyEx(bin, bin, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::morphologyEx(bin, bin, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bin, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int best = -1;
  double best_area = 0;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {
      best_area = a;
      best = static_cast<int>(i);
    }
  }
  const double frame_area = static_cast<double>(small.cols) * small.rows;
  if (best < 0 || best_area < o.min_sheet_area_fraction * frame_area) {
    r.detail = "no bright region large enough for a sheet";
    return r;
  }
  const auto& contour = contours[best];
  {
    // The sheet is clearly brighter than what surrounds it.
    cv::Mat inside = cv::Mat::zeros(small.size(), CV_8U);
    cv::drawContours(inside, contours, best, cv::Scalar(255), cv::FILLED);
    const double in = cv::mean(small, inside)[0], out = cv::mean(small, ~inside)[0];
    if (in < 1.4 * out || in - out < 30) {
      r.detail = "no region bright enough against its surroundings";
      return r;
    }
  }
  int border_points = 0;
  for (const auto& p : contour)
    if (p.x <= 1 || p.y <= 1 || p.x >= small.cols - 2 || p.y >= small.rows - 2) ++border_points;
  if (border_points > 0.02 * static_cast<double>(contour.size())) {
    r.status = SheetStatus::kCutOff;
    r.detail = "the paper touches the edge of the photo";
    return r;
  }
  std::vector<cv::Point> hull;
  cv::convexHull(contour, hull);
  std::vector<cv::Point> approx;
  cv::approxPolyDP(hull, approx, 0.02 * cv::arcLength(hull, true), true);
  if (approx.size() < 4) {
    r.detail = "the bright region is not a quadrilateral";
    return r;
  }
  std::array<cv::Point2f, 4> quad{};
  if (approx.size() == 4) {
    for (int i = 0; i < 4; ++i) quad[i] = cv::Point2f(approx[i]);
  } else {
    // A covered or torn corner cuts the hull: start from its four longest sides.
    const int n = static_cast<int>(approx.size());
    std::vector<int> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    auto len = [&](int i) { return cv::norm(approx[(i + 1) % n] - approx[i]); };
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return len(a) > len(b); });
    idx.resize(4);
    std::sort(idx.begin(), idx.end());
    for (int k = 0; k < 4; ++k) {
      const cv::Point2d a0(approx[idx[k]]), a1(approx[(idx[k] + 1) % n]);
      const cv::Point2d b0(approx[idx[(k + 1) % 4]]), b1(approx[(idx[(k + 1) % 4] + 1) % n]);
      const auto x =
          intersect({a0, (a1 - a0) / cv::norm(a1 - a0)}, {b0, (b1 - b0) / cv::norm(b1 - b0)});
      if (!x) {
        r.status = SheetStatus::kCornerCovered;
        r.detail = "the paper's sides do not meet";
        return r;
      }
      quad[(k + 1) % 4] = cv::Point2f(static_cast<float>(x->x), static_cast<float>(x->y));
    }
  }
  const auto fitted = fit_sides(contour, order_clockwise(quad));
  if (!fitted) {
    r.status = approx.size() == 4 ? SheetStatus::kNoSheet : SheetStatus::kCornerCovered;
    r.detail = "the paper's sides are not straight";
    return r;
  }
  quad = *fitted;
  {
    std::vector<cv::Point2f> qv(quad.begin(), quad.end());
    const double quad_area = std::abs(cv::contourArea(qv));
    for (const auto& p : quad)
      if (p.x < -2 || p.y < -2 || p.x > small.cols + 1 || p.y > small.rows + 1) {
        r.status = SheetStatus::kCutOff;
        r.detail = "a recovered corner lies outside the photo";
        return r;
      }
    if (quad_area <= 0 || best_area / quad_area < o.min_covered_fill) {
      r.status = SheetStatus::kCornerCovered;
      r.detail = "too much of the paper is covered";
      return r;
    }
  }
  std::vector<cv::Point2f> qv(quad.begin(), quad.end());
  if (!cv::isContourConvex(qv)) {
    r.detail = "the bright region is not convex";
    return r;
  }
  for (auto& p : quad) p = cv::Point2f((p.x + 0.5f) / f - 0.5f, (p.y + 0.5f) / f - 0.5f);
  quad = refine_quad(gray_f, order_clockwise(quad), std::max(4.0, 2.5 / f), true, nullptr);
  r.status = SheetStatus::kFound;
  r.corners = order_clockwise(quad);
  return r;
}

}  // namespace

SheetDetection detect_sheet(const cv::Mat& photo, const SheetDetectionOptions& o) {
  SheetDetection det;
  if (photo.empty() || photo.type() != CV_8UC3) {
    det.detail = "not an 8-bit colour photo";
    return det;
  }
  cv::Mat gray, gray_f, whiteness;
  cv::cvtColor(photo, gray, cv::COLOR_BGR2GRAY);
  // Edges are located in linear light: optical blur mixes light linearly, so only there is the
  // steepest point of a blurred edge where the edge really is (in sRGB values a black square
  // looks smaller when blurred).
  {
    cv::Mat lut(1, 256, CV_32F);
    for (int i = 0; i < 256; ++i)
      lut.at<float>(0, i) = static_cast<float>(255.0 * srgb_to_linear(i / 255.0));
    gray_f.create(gray.size(), CV_32F);
    for (int y = 0; y < gray.rows; ++y) {
      const uchar* src = gray.ptr<uchar>(y);
      float* dst = gray_f.ptr<float>(y);
      for (int x = 0; x < gray.cols; ++x) dst[x] = lut.at<float>(0, src[x]);
    }
  }
  cv::GaussianBlur(gray_f, gray_f, cv::Size(0, 0), 1.0);
  {
    std::vector<cv::Mat> ch;
    cv::split(photo, ch);
    whiteness = cv::min(cv::min(ch[0], ch[1]), ch[2]);
  }
  const double tol =
      o.frame_tolerance_fraction * std::hypot(static_cast<double>(photo.cols), photo.rows);

  const std::vector<MarkerHit> hits = find_markers(gray, gray_f, o);
  int count[2] = {0, 0};
  for (const auto& h : hits) ++count[h.paper == PaperSize::kA4 ? 0 : 1];
  const PaperSize marker_paper = count[1] > count[0] ? PaperSize::kLetter : PaperSize::kA4;
  const int markers = std::max(count[0], count[1]);
  det.markers_found = markers;

  if (markers >= o.min_markers) {
    double rms = 0;
    if (auto h = marker_homography(hits, marker_paper, o.marker_inlier_px, &rms)) {
      det.method = SheetMethod::kMarkers;
      det.paper = marker_paper;
      det.photo_to_sheet = *h;
      det.marker_rms_px = rms;
      det.corners = project_sheet(*h, marker_paper);
      if (!inside_frame(det.corners, photo.size(), tol)) {
        det.status = SheetStatus::kCutOff;
        det.detail = "a corner of the sheet lies outside the photo";
        return det;
      }
      // Where the paper stands out from the table, its own edges fix the sheet exactly (and
      // absorb a print that was scaled to fit the page); the markers remain the guide.
      double diag = 0;
      for (int k = 0; k < 2; ++k) diag += 0.5 * cv::norm(det.corners[k + 2] - det.corners[k]);
      const double search = std::max(4.0, 0.012 * diag);
      int lines = 0;
      const auto edges = refine_quad(gray_f, det.corners, search, true, &lines);
      bool moved_little = true;
      for (int k = 0; k < 4; ++k)
        moved_little = moved_little && cv::norm(edges[k] - det.corners[k]) < search;
      std::string how = "markers";
      if (lines == 4 && moved_little && inside_frame(edges, photo.size(), tol)) {
        det.corners = edges;
        const auto sc = sheet_corners(marker_paper);
        det.photo_to_sheet = cv::Matx33d(cv::getPerspectiveTransform(edges.data(), sc.data()));
        how = "markers and paper edges";
      }
      det.status = SheetStatus::kFound;
      det.detail =
          std::to_string(markers) + " " + how + ", marker residual " + std::to_string(rms) + " px";
      return det;
    }
  }

  const QuadResult quad = find_paper_quad(whiteness, gray_f, o);
  if (quad.status == SheetStatus::kFound) {
    // Landscape: the longer pair of sides is the top and bottom.
    std::array<cv::Point2f, 4> c = quad.corners;
    double aspect = rectified_aspect(c, photo.size());
    if (aspect < 1.0) {
      std::rotate(c.begin(), c.begin() + 1, c.end());
      aspect = rectified_aspect(c, photo.size());
    }
    PaperSize paper =
        aspect > std::sqrt(sheet_aspect(PaperSize::kA4) * sheet_aspect(PaperSize::kLetter))
            ? PaperSize::kA4
            : PaperSize::kLetter;
    if (markers > 0) paper = marker_paper;
    auto homography = [&](const std::array<cv::Point2f, 4>& corners) {
      const auto sc = sheet_corners(paper);
      return cv::Matx33d(cv::getPerspectiveTransform(corners.data(), sc.data()));
    };
    cv::Matx33d h = homography(c);
    if (markers > 0) {
      // The visible markers say which way is up: try the sheet turned half a turn.
      std::array<cv::Point2f, 4> turned = c;
      std::rotate(turned.begin(), turned.begin() + 2, turned.end());
      const cv::Matx33d h_turned = homography(turned);
      auto misfit = [&](const cv::Matx33d& hm) {
        double e = 0;
        for (const auto& hit : hits) {
          if (hit.paper != paper) continue;
          const auto t = marker_corners(paper, hit.corner);
          for (int i = 0; i < 4; ++i) e += cv::norm(apply(hm, hit.corners[i]) - t[i]);
        }
        return e;
      };
      if (misfit(h_turned) < misfit(h)) {
        c = turned;
        h = h_turned;
      }
    }
    det.status = SheetStatus::kFound;
    det.method = SheetMethod::kPaperOutline;
    det.paper = paper;
    det.corners = c;
    det.photo_to_sheet = h;
    det.detail = "paper outline, aspect " + std::to_string(aspect);
    return det;
  }

  // Nothing to rectify with: tell a cut-off sheet from a covered one.
  if (markers > 0) {
    double rms = 0;
    if (auto h = marker_homography(hits, marker_paper, o.marker_inlier_px, &rms)) {
      const auto corners = project_sheet(*h, marker_paper);
      det.status = inside_frame(corners, photo.size(), tol) ? SheetStatus::kCornerCovered
                                                            : SheetStatus::kCutOff;
      det.detail = std::to_string(markers) + " markers only; " + quad.detail;
      return det;
    }
  }
  det.status = quad.status == SheetStatus::kCutOff ? SheetStatus::kCutOff : quad.status;
  det.detail = quad.detail;
  return det;
}

}  // namespace cs::capture
