#include "tests/pipeline/texture/inpaint_test_util.h"

#include "pipeline/texture/disc_features.h"
#include "pipeline/texture/inpaint_surface.h"
#include "pipeline/texture/poisson_fill.h"
#include "pipeline/texture/target_parameterization.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <map>

namespace cs::testing {

namespace {

void orient_outward(TriMesh& m) {
  double volume = 0;
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  if (volume < 0) m.F.col(1).swap(m.F.col(2));
}

Eigen::Vector3d point_of(const TriMesh& m, int f, float b1, float b2) {
  return (1.0 - b1 - b2) * m.V.row(m.F(f, 0)).transpose() + b1 * m.V.row(m.F(f, 1)).transpose() +
         b2 * m.V.row(m.F(f, 2)).transpose();
}

double luma(const cv::Vec3f& bgr) { return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]; }

std::vector<int> flagged(const TexturedMesh& m) {
  std::vector<int> faces;
  for (int f = 0; f < m.num_faces(); ++f)
    if (!m.ill_textured.empty() && m.ill_textured[f]) faces.push_back(f);
  return faces;
}

}  // namespace

TriMesh icosphere(int subdivisions, double radius) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.insert(next.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
    }
    f = next;
  }
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = radius * v[i];
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  orient_outward(m);
  return m;
}

TriMesh torus(int major_segments, int minor_segments, double major_radius, double minor_radius) {
  TriMesh m;
  m.V.resize(major_segments * minor_segments, 3);
  m.F.resize(2 * major_segments * minor_segments, 3);
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const double u = 2 * M_PI * i / major_segments, w = 2 * M_PI * j / minor_segments;
      m.V.row(i * minor_segments + j) << (major_radius + minor_radius * std::cos(w)) * std::cos(u),
          (major_radius + minor_radius * std::cos(w)) * std::sin(u), minor_radius * std::sin(w);
    }
  int k = 0;
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const int a = i * minor_segments + j, b = ((i + 1) % major_segments) * minor_segments + j;
      const int c = ((i + 1) % major_segments) * minor_segments + (j + 1) % minor_segments;
      const int d = i * minor_segments + (j + 1) % minor_segments;
      m.F.row(k++) << a, b, c;
      m.F.row(k++) << a, c, d;
    }
  orient_outward(m);
  return m;
}

TriMesh cube_sphere(int n, double radius) {
  std::vector<Eigen::Vector3d> v;
  std::map<std::array<long, 3>, int> index;  // welds the cube's shared edges
  std::vector<Eigen::Vector3i> f;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const std::array<long, 3> key = {std::lround(p.x() * 1e6), std::lround(p.y() * 1e6),
                                     std::lround(p.z() * 1e6)};
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    v.push_back(p);
    return index[key] = static_cast<int>(v.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      std::vector<int> grid;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d p;
          p[axis] = side;
          p[(axis + 1) % 3] = -1 + 2.0 * i / n;
          p[(axis + 2) % 3] = -1 + 2.0 * j / n;
          grid.push_back(vertex(p));
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int a = grid[i * (n + 1) + j], b = grid[(i + 1) * (n + 1) + j],
                    c = grid[(i + 1) * (n + 1) + j + 1], d = grid[i * (n + 1) + j + 1];
          f.push_back(side > 0 ? Eigen::Vector3i(a, b, c) : Eigen::Vector3i(a, c, b));
          f.push_back(side > 0 ? Eigen::Vector3i(a, c, d) : Eigen::Vector3i(a, d, c));
        }
    }
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < v.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = radius * v[i].normalized();
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  // Each face's orientation per side is fixed by the winding above; make all agree outward.
  for (int i = 0; i < m.F.rows(); ++i) {
    const Eigen::Vector3d a = m.V.row(m.F(i, 0)), b = m.V.row(m.F(i, 1)), c = m.V.row(m.F(i, 2));
    if ((b - a).cross(c - a).dot(a + b + c) < 0) std::swap(m.F(i, 1), m.F(i, 2));
  }
  return m;
}

TriMesh creature_blob(int subdivisions, double radius) {
  return creature_shape(icosphere(subdivisions, 1.0), radius);
}

TriMesh creature_shape(TriMesh m, double radius) {
  const Eigen::Vector3d head = Eigen::Vector3d(0.8, 0.6, 0).normalized();
  const std::vector<Eigen::Vector3d> legs = {Eigen::Vector3d(0.6, -0.8, 0.5).normalized(),
                                             Eigen::Vector3d(0.6, -0.8, -0.5).normalized(),
                                             Eigen::Vector3d(-0.6, -0.8, 0.5).normalized(),
                                             Eigen::Vector3d(-0.6, -0.8, -0.5).normalized()};
  for (int i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d d = m.V.row(i).transpose();
    double r = 1.0 + 0.35 * std::exp(-(d - head).squaredNorm() / 0.12);
    for (const auto& l : legs) r += 0.3 * std::exp(-(d - l).squaredNorm() / 0.05);
    m.V.row(i) = radius * r * Eigen::Vector3d(1.4 * d.x(), d.y(), 0.9 * d.z()).transpose();
  }
  orient_outward(m);
  return m;
}

ColourField stripes(const Eigen::Vector3d& direction, double period) {
  const Eigen::Vector3d d = direction.normalized();
  return [d, period](const Eigen::Vector3d& p) {
    const double s = std::sin(2 * M_PI * p.dot(d) / period);
    const double t = 0.5 + 0.5 * std::tanh(3.0 * s);  // soft-edged bands
    const cv::Vec3f a(40, 170, 230), b(120, 40, 30);  // BGR: orange, dark blue
    return cv::Vec3f(static_cast<float>(a[0] * t + b[0] * (1 - t)),
                     static_cast<float>(a[1] * t + b[1] * (1 - t)),
                     static_cast<float>(a[2] * t + b[2] * (1 - t)));
  };
}

ColourField spots(double spacing, double spot_radius) {
  return [spacing, spot_radius](const Eigen::Vector3d& p) {
    const Eigen::Vector3d cell = (p / spacing).array().floor();
    double best = 1e30;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3d c = cell + Eigen::Vector3d(dx, dy, dz);
          const Eigen::Vector3d centre = (c + Eigen::Vector3d::Constant(0.5)) * spacing;
          best = std::min(best, (p - centre).norm());
        }
    const double t = 0.5 + 0.5 * std::tanh((spot_radius - best) / (0.08 * spot_radius));
    const cv::Vec3f spot(60, 60, 200), ground(150, 210, 150);  // red spots on light green
    return cv::Vec3f(static_cast<float>(spot[0] * t + ground[0] * (1 - t)),
                     static_cast<float>(spot[1] * t + ground[1] * (1 - t)),
                     static_cast<float>(spot[2] * t + ground[2] * (1 - t)));
  };
}

TexturedMesh bake(const TriMesh& mesh, const ColourField& field, int size, int free_rows,
                  cv::Rect* free_rect) {
  TexturedMesh tm;
  tm.mesh = mesh;
  tm.texture = cv::Mat(size, size, CV_8UC3, cv::Scalar::all(0));
  tm.face_uv = Eigen::MatrixX3i::Zero(mesh.F.rows(), 3);
  tm.uv.resize(0, 2);
  double area = 0;
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  const std::vector<std::uint8_t> all(static_cast<size_t>(mesh.F.rows()), 1);
  TargetParameterizationOptions options;
  options.texels_per_unit = std::sqrt(0.5 * size * (size - free_rows) / area);
  options.max_chart_faces = 2000;
  const cv::Rect charts(0, 0, size, size - free_rows);
  TargetParameterization param = parameterize_target(tm, all, charts, options);
  cv::Mat lab = bgr_to_lab(param.mesh.texture);
  const TargetTexels texels = target_texels(param, all, SurfaceTexture{&param.mesh, lab});
  for (int t = 0; t < texels.size(); ++t) {
    const SurfacePoint& p = texels.point[t];
    const cv::Vec3f c = field(point_of(mesh, p.face, p.b1, p.b2));
    param.mesh.texture.at<cv::Vec3b>(texels.atlas[t]) =
        cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                  cv::saturate_cast<uchar>(c[2]));
  }
  param.mesh.ill_textured.assign(static_cast<size_t>(mesh.F.rows()), 0);
  if (free_rect) *free_rect = cv::Rect(0, size - free_rows, size, free_rows);
  return param.mesh;
}

void cut_hole(TexturedMesh& mesh, const Eigen::Vector3d& center, double radius) {
  mesh.ill_textured.assign(static_cast<size_t>(mesh.num_faces()), 0);
  std::vector<int> faces;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d c = point_of(mesh.mesh, f, 1.0f / 3, 1.0f / 3);
    if ((c - center).norm() < radius) {
      mesh.ill_textured[f] = 1;
      faces.push_back(f);
    }
  }
  for_each_texel(mesh, faces, [&](int x, int y, int, float, float) {
    mesh.texture.at<cv::Vec3b>(y, x) = cv::Vec3b(255, 0, 255);
  });
}

RegionQuality region_quality(const TexturedMesh& result, const ColourField& field) {
  RegionQuality q;
  double sse = 0;
  cv::Rect box;
  std::vector<std::pair<cv::Point, std::pair<cv::Vec3f, cv::Vec3f>>> texels;
  for_each_texel(result, flagged(result), [&](int x, int y, int f, float b1, float b2) {
    const cv::Vec3f gt = field(point_of(result.mesh, f, b1, b2));
    const cv::Vec3b r = result.texture.at<cv::Vec3b>(y, x);
    for (int c = 0; c < 3; ++c) sse += (gt[c] - r[c]) * (gt[c] - r[c]);
    texels.push_back({{x, y}, {gt, cv::Vec3f(r[0], r[1], r[2])}});
    box = box.area() ? (box | cv::Rect(x, y, 1, 1)) : cv::Rect(x, y, 1, 1);
  });
  q.texels = static_cast<int>(texels.size());
  if (texels.empty()) return q;
  const double mse = sse / (3.0 * texels.size());
  q.psnr = 10 * std::log10(255.0 * 255.0 / std::max(mse, 1e-10));
  cv::Mat a(box.size(), CV_32F, cv::Scalar(0)), b = a.clone(),
                                                mask(box.size(), CV_8U, cv::Scalar(0));
  for (const auto& [p, v] : texels) {
    a.at<float>(p - box.tl()) = static_cast<float>(luma(v.first));
    b.at<float>(p - box.tl()) = static_cast<float>(luma(v.second));
    mask.at<uchar>(p - box.tl()) = 255;
  }
  auto blur = [](const cv::Mat& m) {
    cv::Mat o;
    cv::GaussianBlur(m, o, cv::Size(11, 11), 1.5);
    return o;
  };
  const cv::Mat ma = blur(a), mb = blur(b);
  const cv::Mat saa = blur(a.mul(a)) - ma.mul(ma), sbb = blur(b.mul(b)) - mb.mul(mb),
                sab = blur(a.mul(b)) - ma.mul(mb);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  cv::Mat inner;
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(11, 11)));
  if (cv::countNonZero(inner) == 0) inner = mask;
  double sum = 0;
  int n = 0;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      if (!inner.at<uchar>(y, x)) continue;
      const double mu_a = ma.at<float>(y, x), mu_b = mb.at<float>(y, x);
      sum += ((2 * mu_a * mu_b + c1) * (2 * sab.at<float>(y, x) + c2)) /
             ((mu_a * mu_a + mu_b * mu_b + c1) * (saa.at<float>(y, x) + sbb.at<float>(y, x) + c2));
      ++n;
    }
  q.ssim = n ? sum / n : 0;
  return q;
}

StripeFit stripe_period(const TexturedMesh& result, const ColourField& field,
                        const Eigen::Vector3d& direction, double expected_period) {
  std::vector<double> s, lr, lg;
  const Eigen::Vector3d d = direction.normalized();
  for_each_texel(result, flagged(result), [&](int x, int y, int f, float b1, float b2) {
    const Eigen::Vector3d p = point_of(result.mesh, f, b1, b2);
    const cv::Vec3b r = result.texture.at<cv::Vec3b>(y, x);
    s.push_back(p.dot(d));
    lr.push_back(luma(cv::Vec3f(r[0], r[1], r[2])));
    lg.push_back(luma(field(p)));
  });
  StripeFit fit;
  if (s.empty()) return fit;
  auto centred = [](std::vector<double> v) {
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double& x : v) x -= m;
    return v;
  };
  lr = centred(lr);
  lg = centred(lg);
  auto amplitude = [&](const std::vector<double>& l, double period) {
    std::complex<double> acc = 0;
    for (size_t i = 0; i < s.size(); ++i) acc += l[i] * std::polar(1.0, 2 * M_PI * s[i] / period);
    return std::abs(acc) / static_cast<double>(s.size());
  };
  double best = -1;
  for (int i = 0; i <= 400; ++i) {
    const double p = expected_period * (0.5 + i / 400.0);
    const double a = amplitude(lr, p);
    if (a > best) {
      best = a;
      fit.period = p;
    }
  }
  fit.relative_amplitude = best / std::max(amplitude(lg, expected_period), 1e-12);
  return fit;
}

SeamMeasure seam_gradient(const TexturedMesh& result) {
  const Eigen::MatrixX3i adjacency = face_adjacency(result.mesh.F);
  const cv::Mat lab = bgr_to_lab(result.texture);
  const SurfaceTexture texture{&result, lab};
  std::vector<char> near_target(static_cast<size_t>(result.mesh.V.rows()), 0);
  for (int f = 0; f < result.num_faces(); ++f)
    if (result.ill_textured[f])
      for (int k = 0; k < 3; ++k) near_target[result.mesh.F(f, k)] = 1;
  // Point in face f near the middle of its edge k (80% edge midpoint, 20% opposite corner).
  auto inner_point = [&](int f, int a, int b) {
    float bary[3] = {0.2f, 0.2f, 0.2f};
    for (int k = 0; k < 3; ++k)
      if (result.mesh.F(f, k) == a || result.mesh.F(f, k) == b) bary[k] = 0.4f;
    return SurfacePoint{f, bary[1], bary[2]};
  };
  double boundary = 0, source = 0;
  int nb = 0, ns = 0;
  for (int f = 0; f < result.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = adjacency(f, k);
      if (g < 0 || g < f) continue;
      const bool tf = result.ill_textured[f], tg = result.ill_textured[g];
      const int a = result.mesh.F(f, k), b = result.mesh.F(f, (k + 1) % 3);
      const SurfacePoint pf = inner_point(f, a, b), pg = inner_point(g, a, b);
      const double dist =
          (point_of(result.mesh, f, pf.b1, pf.b2) - point_of(result.mesh, g, pg.b1, pg.b2)).norm();
      const double grad = (texture.colour(pf) - texture.colour(pg)).norm() / std::max(dist, 1e-12);
      if (tf != tg) {
        boundary += grad;
        ++nb;
      } else if (!tf && !near_target[a] && !near_target[b]) {
        source += grad;
        ++ns;
      }
    }
  }
  return {nb ? boundary / nb : 0, ns ? source / ns : 0};
}

std::vector<InpaintScene> inpaint_scenes() {
  const TriMesh sphere = icosphere(4, 100), ring = torus(96, 32, 100, 40),
                blob = creature_blob(4, 80);
  const Eigen::Vector3d across_z(0, 0.3, 1), across_x(1, 0.3, 0);
  const double period = 24;
  return {{"sphere_stripes",
           sphere,
           stripes(across_z, period),
           {100, 0, 0},
           40,
           {1, 0, 0},
           across_z,
           period},
          {"sphere_spots", sphere, spots(30, 8), {0, 100, 0}, 40, {0, 1, 0}},
          {"torus_stripes",
           ring,
           stripes(across_z, period),
           {0, 140, 0},
           38,
           {0, 1, 0.3},
           across_z,
           period},
          {"torus_spots", ring, spots(30, 8), {100, 0, 40}, 40, {0.3, 0, 1}},
          {"creature_stripes",
           blob,
           stripes(across_x, period),
           {0, 0, 72},
           38,
           {0, 0, 1},
           across_x,
           period},
          {"creature_spots", blob, spots(22, 6), {0, 0, 72}, 38, {0, 0, 1}}};
}

cv::Mat render_view(const TexturedMesh& mesh, const Eigen::Vector3d& view_dir, int size) {
  const Eigen::Vector3d d = view_dir.normalized();
  const Eigen::Vector3d right = d.unitOrthogonal(), up = d.cross(right);
  const auto& V = mesh.mesh.V;
  Eigen::MatrixX3d P(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i)
    P.row(i) << V.row(i).dot(right), V.row(i).dot(up), V.row(i).dot(d);
  const double lo_x = P.col(0).minCoeff(), hi_x = P.col(0).maxCoeff(), lo_y = P.col(1).minCoeff(),
               hi_y = P.col(1).maxCoeff();
  const double scale = 0.95 * size / std::max(hi_x - lo_x, hi_y - lo_y);
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  cv::Mat image(size, size, CV_8UC3, cv::Scalar::all(255));
  cv::Mat depth(size, size, CV_64F, cv::Scalar(-1e300));
  const Eigen::MatrixX3d normals = face_normals(V, mesh.mesh.F);
  const cv::Mat lab = bgr_to_lab(mesh.texture);
  const SurfaceTexture texture{&mesh, lab};
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double facing = normals.row(f).dot(d);
    if (facing <= 0) continue;
    Eigen::Vector3d s[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = P.row(mesh.mesh.F(f, k));
      s[k] = {0.5 * size + (p.x() - cx) * scale, 0.5 * size - (p.y() - cy) * scale, p.z()};
    }
    const double det =
        (s[1] - s[0]).x() * (s[2] - s[0]).y() - (s[2] - s[0]).x() * (s[1] - s[0]).y();
    if (std::abs(det) < 1e-12) continue;
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
    const int x1 =
        std::min(size - 1, static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
    const int y1 =
        std::min(size - 1, static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5 - s[0].x(), py = y + 0.5 - s[0].y();
        const double b1 = (px * (s[2] - s[0]).y() - py * (s[2] - s[0]).x()) / det;
        const double b2 = ((s[1] - s[0]).x() * py - (s[1] - s[0]).y() * px) / det;
        if (b1 < 0 || b2 < 0 || b1 + b2 > 1) continue;
        const double z = (1 - b1 - b2) * s[0].z() + b1 * s[1].z() + b2 * s[2].z();
        if (z <= depth.at<double>(y, x)) continue;
        depth.at<double>(y, x) = z;
        const Eigen::Vector3f c =
            texture.colour({f, static_cast<float>(b1), static_cast<float>(b2)});
        cv::Vec3b bgr = lab_to_bgr(c);
        const double shade = 0.55 + 0.45 * facing;
        for (int k = 0; k < 3; ++k) bgr[k] = cv::saturate_cast<uchar>(bgr[k] * shade);
        image.at<cv::Vec3b>(y, x) = bgr;
      }
  }
  return image;
}

}  // namespace cs::testing
