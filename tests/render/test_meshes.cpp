#include "tests/render/test_meshes.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <sstream>

#include <cmath>
#include <cstdio>
#include <limits>

namespace cs::render::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::MatrixX2d drawing_projection(const Eigen::MatrixX3d& V, cv::Size drawing_size) {
  Eigen::MatrixX2d uv(V.rows(), 2);
  uv.col(0) = V.col(0) / drawing_size.width;
  uv.col(1) = V.col(1) / drawing_size.height;
  return uv;
}

// Grid sphere: vertex (ring r, segment s), poles shared. Returns V and F.
void sphere_grid(const Eigen::Vector3d& centre, double radius, int rings, int segments,
                 Eigen::MatrixX3d& V, Eigen::MatrixX3i& F) {
  V.resize(2 + (rings - 1) * segments, 3);
  V.row(0) = (centre - Eigen::Vector3d(0, radius, 0)).transpose();  // south pole
  V.row(1) = (centre + Eigen::Vector3d(0, radius, 0)).transpose();  // north pole
  auto index = [&](int r, int s) { return 2 + (r - 1) * segments + (s % segments); };
  for (int r = 1; r < rings; ++r) {
    const double lat = -kPi / 2 + kPi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double lon = 2 * kPi * s / segments;
      V.row(index(r, s)) =
          (centre + radius * Eigen::Vector3d(std::cos(lat) * std::sin(lon), std::sin(lat),
                                             std::cos(lat) * std::cos(lon)))
              .transpose();
    }
  }
  std::vector<Eigen::Vector3i> faces;
  for (int s = 0; s < segments; ++s) {
    faces.emplace_back(0, index(1, s + 1), index(1, s));
    faces.emplace_back(1, index(rings - 1, s), index(rings - 1, s + 1));
    for (int r = 1; r + 1 < rings; ++r) {
      faces.emplace_back(index(r, s), index(r, s + 1), index(r + 1, s + 1));
      faces.emplace_back(index(r, s), index(r + 1, s + 1), index(r + 1, s));
    }
  }
  F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = faces[i];
}

cv::Vec3b sample_bilinear(const cv::Mat& texture, double u, double v) {
  // Texel (c, r) has its centre at ((c + 0.5) / W, 1 - (r + 0.5) / H).
  const double x = u * texture.cols - 0.5;
  const double y = (1.0 - v) * texture.rows - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int c, int r) {
    return cv::Vec3d(texture.at<cv::Vec3b>(std::clamp(r, 0, texture.rows - 1),
                                           std::clamp(c, 0, texture.cols - 1)));
  };
  const cv::Vec3d value = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                          fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
  return cv::Vec3b(cv::saturate_cast<uchar>(value[0]), cv::saturate_cast<uchar>(value[1]),
                   cv::saturate_cast<uchar>(value[2]));
}

}  // namespace

const cv::Vec3b kBoxFaceColours[6] = {{0, 0, 230},   {0, 200, 0},   {230, 0, 0},
                                      {0, 220, 220}, {220, 0, 220}, {220, 220, 0}};

TexturedMesh projected_rectangle(double x0, double y0, double x1, double y1, double z,
                                 cv::Size drawing_size, const cv::Mat& texture) {
  TexturedMesh m;
  m.mesh.V.resize(4, 3);
  m.mesh.V << x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z;
  m.mesh.F.resize(2, 3);
  m.mesh.F << 0, 1, 2, 0, 2, 3;
  m.uv = drawing_projection(m.mesh.V, drawing_size);
  m.face_uv = m.mesh.F;
  m.texture = texture;
  return m;
}

TexturedMesh projected_sphere(const Eigen::Vector3d& centre, double radius, int rings, int segments,
                              cv::Size drawing_size, const cv::Mat& texture) {
  TexturedMesh m;
  sphere_grid(centre, radius, rings, segments, m.mesh.V, m.mesh.F);
  m.uv = drawing_projection(m.mesh.V, drawing_size);
  m.face_uv = m.mesh.F;
  m.texture = texture;
  return m;
}

TexturedMesh lat_long_sphere(const Eigen::Vector3d& centre, double radius, int rings, int segments,
                             const cv::Mat& texture) {
  TexturedMesh m;
  sphere_grid(centre, radius, rings, segments, m.mesh.V, m.mesh.F);
  // uv per face corner so that the seam (s = segments -> u = 1) and the poles split cleanly.
  const Eigen::Index nf = m.mesh.F.rows();
  m.uv.resize(nf * 3, 2);
  m.face_uv.resize(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) mid += m.mesh.V.row(m.mesh.F(f, k)).transpose() - centre;
    const double mid_lon = std::atan2(mid.x(), mid.z());
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = (m.mesh.V.row(m.mesh.F(f, k)).transpose() - centre) / radius;
      double lon = std::atan2(p.x(), p.z());
      if (std::hypot(p.x(), p.z()) < 1e-9) lon = mid_lon;  // pole: the face's own longitude
      if (lon - mid_lon > kPi) lon -= 2 * kPi;
      if (mid_lon - lon > kPi) lon += 2 * kPi;
      const double lat = std::asin(std::clamp(p.y(), -1.0, 1.0));
      m.uv.row(3 * f + k) << (lon + kPi) / (2 * kPi), (lat + kPi / 2) / kPi;
      m.face_uv(f, k) = static_cast<int>(3 * f + k);
    }
  }
  m.texture = texture;
  return m;
}

TexturedMesh coloured_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TexturedMesh m;
  m.texture = cv::Mat(2, 3, CV_8UC3);
  for (int i = 0; i < 6; ++i) m.texture.at<cv::Vec3b>(i / 3, i % 3) = kBoxFaceColours[i];
  // Per face: 4 corners CCW seen from outside.
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  const double quads[6][4][3] = {
      {{x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}},  // +X
      {{x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}},  // -X
      {{x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {x0, y1, z0}},  // +Y
      {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},  // -Y
      {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}},  // +Z
      {{x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}},  // -Z
  };
  m.mesh.V.resize(24, 3);
  m.mesh.F.resize(12, 3);
  m.uv.resize(6, 2);
  m.face_uv.resize(12, 3);
  for (int q = 0; q < 6; ++q) {
    for (int k = 0; k < 4; ++k)
      m.mesh.V.row(4 * q + k) << quads[q][k][0], quads[q][k][1], quads[q][k][2];
    m.mesh.F.row(2 * q) << 4 * q, 4 * q + 1, 4 * q + 2;
    m.mesh.F.row(2 * q + 1) << 4 * q, 4 * q + 2, 4 * q + 3;
    // The centre of texel (q % 3, q / 3).
    m.uv.row(q) << (q % 3 + 0.5) / 3.0, 1.0 - (q / 3 + 0.5) / 2.0;
    m.face_uv.row(2 * q).setConstant(q);
    m.face_uv.row(2 * q + 1).setConstant(q);
  }
  return m;
}

cv::Mat smooth_texture(cv::Size size) {
  cv::Mat t(size, CV_8UC3);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const double x = (c + 0.5) / size.width, y = (r + 0.5) / size.height;
      t.at<cv::Vec3b>(r, c) =
          cv::Vec3b(cv::saturate_cast<uchar>(255 * x), cv::saturate_cast<uchar>(255 * y),
                    cv::saturate_cast<uchar>(128 + 100 * std::sin(9 * x) * std::cos(7 * y)));
    }
  }
  return t;
}

cv::Mat drawing_like_texture(cv::Size size) {
  cv::Mat t(size, CV_8UC3, cv::Scalar(250, 250, 250));
  const int s = std::min(size.width, size.height);
  cv::circle(t, {size.width / 2, size.height / 2}, s * 3 / 8, cv::Scalar(60, 170, 240), cv::FILLED);
  cv::circle(t, {size.width / 2, size.height / 2}, s * 3 / 8, cv::Scalar(30, 30, 30), 3);
  cv::circle(t, {size.width * 2 / 5, size.height * 2 / 5}, s / 14, cv::Scalar(255, 255, 255),
             cv::FILLED);
  cv::circle(t, {size.width * 2 / 5, size.height * 2 / 5}, s / 30, cv::Scalar(20, 20, 20),
             cv::FILLED);
  cv::line(t, {size.width / 3, size.height * 2 / 3}, {size.width * 2 / 3, size.height * 2 / 3},
           cv::Scalar(40, 40, 200), 4);
  cv::rectangle(t, {size.width / 10, size.height / 10}, {size.width / 5, size.height / 4},
                cv::Scalar(200, 90, 40), cv::FILLED);
  return t;
}

TexturedMesh read_textured_obj(const std::string& obj_file, const std::string& texture_png,
                               double scale, std::string& error) {
  std::ifstream in(obj_file);
  if (!in) {
    error = "cannot open " + obj_file;
    return {};
  }
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector2d> uvs;
  std::vector<Eigen::Vector3i> faces, face_uvs;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ls >> p.x() >> p.y() >> p.z();
      positions.push_back(scale * p);
    } else if (tag == "vt") {
      Eigen::Vector2d t;
      ls >> t.x() >> t.y();
      uvs.push_back(t);
    } else if (tag == "f") {
      Eigen::Vector3i f, t;
      for (int k = 0; k < 3; ++k) {
        std::string corner;
        ls >> corner;
        if (std::sscanf(corner.c_str(), "%d/%d", &f[k], &t[k]) != 2) {
          error = "face corner '" + corner + "' has no vt";
          return {};
        }
      }
      faces.push_back(f.array() - 1);
      face_uvs.push_back(t.array() - 1);
    }
  }
  TexturedMesh m;
  m.mesh.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t i = 0; i < positions.size(); ++i)
    m.mesh.V.row(static_cast<Eigen::Index>(i)) = positions[i];
  m.uv.resize(static_cast<Eigen::Index>(uvs.size()), 2);
  for (size_t i = 0; i < uvs.size(); ++i) m.uv.row(static_cast<Eigen::Index>(i)) = uvs[i];
  m.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  m.face_uv.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) {
    m.mesh.F.row(static_cast<Eigen::Index>(i)) = faces[i];
    m.face_uv.row(static_cast<Eigen::Index>(i)) = face_uvs[i];
  }
  m.texture = cv::imread(texture_png, cv::IMREAD_COLOR);
  if (m.texture.empty()) {
    error = "cannot read " + texture_png;
    return {};
  }
  return m;
}

TexturedMesh two_sphere_creature(cv::Size drawing_size, const cv::Mat& drawing) {
  const double w = drawing_size.width, h = drawing_size.height;
  TexturedMesh body =
      projected_sphere({0.45 * w, 0.4 * h, 0}, 0.3 * h, 40, 80, drawing_size, drawing);
  body.mesh.V.col(2) *= 0.6;  // flatter than round, like a modelled drawing
  body.mesh.V.col(0) = 0.45 * w + 1.3 * (body.mesh.V.col(0).array() - 0.45 * w);
  body.uv.col(0) = body.mesh.V.col(0) / w;
  TexturedMesh head =
      projected_sphere({0.72 * w, 0.68 * h, 0.05 * h}, 0.2 * h, 32, 64, drawing_size, drawing);
  TexturedMesh both = body;
  const Eigen::Index nv = body.mesh.V.rows(), nf = body.mesh.F.rows();
  both.mesh.V.conservativeResize(nv + head.mesh.V.rows(), 3);
  both.mesh.V.bottomRows(head.mesh.V.rows()) = head.mesh.V;
  both.mesh.F.conservativeResize(nf + head.mesh.F.rows(), 3);
  both.mesh.F.bottomRows(head.mesh.F.rows()) = head.mesh.F.array() + static_cast<int>(nv);
  both.uv.conservativeResize(nv + head.uv.rows(), 2);
  both.uv.bottomRows(head.uv.rows()) = head.uv;
  both.face_uv = both.mesh.F;
  return both;
}

cv::Mat reference_render(const TexturedMesh& mesh, const MeshCamera& camera, cv::Mat& covered) {
  const cv::Size size = camera.image_size;
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  covered = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  cv::Mat depth(size, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  const double d = camera.perspective_distance;
  const Eigen::Index nf = mesh.mesh.F.rows();
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3d q[3];
    Eigen::Vector2d s[3];
    double w[3];
    for (int k = 0; k < 3; ++k) {
      q[k] = camera.rotation * (mesh.mesh.V.row(mesh.mesh.F(f, k)).transpose() - camera.pivot);
      w[k] = d > 0 ? (d - q[k].z()) / d : 1.0;
      s[k] = Eigen::Vector2d(camera.pivot_pixel.x() + camera.scale * q[k].x() / w[k],
                             camera.pivot_pixel.y() - camera.scale * q[k].y() / w[k]);
    }
    const double area =
        (s[1] - s[0]).x() * (s[2] - s[0]).y() - (s[1] - s[0]).y() * (s[2] - s[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const int c0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
    const int c1 = std::min(size.width - 1,
                            static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
    const int r0 =
        std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
    const int r1 = std::min(size.height - 1,
                            static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const Eigen::Vector2d p(c + 0.5, r + 0.5);
        auto edge = [&](int a, int b) {
          return ((s[b] - s[a]).x() * (p - s[a]).y() - (s[b] - s[a]).y() * (p - s[a]).x()) / area;
        };
        const double b0 = edge(1, 2), b1 = edge(2, 0), b2 = edge(0, 1);
        if (b0 < 0 || b1 < 0 || b2 < 0) continue;
        // Perspective-correct weights.
        const double p0 = b0 / w[0], p1 = b1 / w[1], p2 = b2 / w[2];
        const double sum = p0 + p1 + p2;
        const double z = (p0 * q[0].z() + p1 * q[1].z() + p2 * q[2].z()) / sum;
        if (z <= depth.at<double>(r, c)) continue;
        depth.at<double>(r, c) = z;
        covered.at<uchar>(r, c) = 255;
        if (mesh.texture.empty()) {
          image.at<cv::Vec3b>(r, c) = cv::Vec3b(200, 200, 200);
          continue;
        }
        Eigen::Vector2d uv = Eigen::Vector2d::Zero();
        const double pw[3] = {p0 / sum, p1 / sum, p2 / sum};
        for (int k = 0; k < 3; ++k) uv += pw[k] * mesh.uv.row(mesh.face_uv(f, k)).transpose();
        image.at<cv::Vec3b>(r, c) = sample_bilinear(mesh.texture, uv.x(), uv.y());
      }
    }
  }
  return image;
}

}  // namespace cs::render::testing
