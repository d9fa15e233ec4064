#include "benchmarks/ground_truth/drawing.h"

#include "pipeline/core/polygon.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

namespace cs::ground_truth {
namespace {

using Vec3 = Eigen::Vector3d;

// Fills the triangles of `mesh` (drawing frame) into `labels` with `label`, nearest surface
// winning when `depth` is given. Pixel (c, r) is sampled at its centre.
void raster(const TriMesh& mesh, int label, int height, cv::Mat1i& labels, cv::Mat1f* depth) {
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 x = mesh.V.row(mesh.F(f, k));
      p[k] = Vec3(x.x(), height - x.y(), x.z());
    }
    const double area = (p[1].x() - p[0].x()) * (p[2].y() - p[0].y()) -
                        (p[2].x() - p[0].x()) * (p[1].y() - p[0].y());
    if (std::abs(area) < 1e-12) continue;
    const int c0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int c1 = std::min(labels.cols - 1,
                            static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int r0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int r1 = std::min(labels.rows - 1,
                            static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const double x = c + 0.5, y = r + 0.5;
        const double w0 =
            ((p[1].x() - x) * (p[2].y() - y) - (p[2].x() - x) * (p[1].y() - y)) / area;
        const double w1 =
            ((p[2].x() - x) * (p[0].y() - y) - (p[0].x() - x) * (p[2].y() - y)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        if (depth) {
          const float z = static_cast<float>(w0 * p[0].z() + w1 * p[1].z() + w2 * p[2].z());
          if (z <= (*depth)(r, c)) continue;
          (*depth)(r, c) = z;
        }
        labels(r, c) = label;
      }
  }
}

// The outer contour of the mask as a simple polygon (image coordinates, pixel centres).
std::vector<Point2> outline_of(const cv::Mat1b& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return {};
  const auto largest = std::max_element(
      contours.begin(), contours.end(),
      [](const auto& a, const auto& b) { return cv::contourArea(a) < cv::contourArea(b); });
  for (const double epsilon : {0.8, 1.2, 2.0, 3.0}) {
    std::vector<cv::Point> simple;
    cv::approxPolyDP(*largest, simple, epsilon, true);
    std::vector<Point2> out;
    for (const cv::Point& p : simple) out.emplace_back(p.x + 0.5, p.y + 0.5);
    if (out.size() >= 3 && out.size() <= 4096 && !polygon::find_self_intersection(out)) return out;
  }
  std::vector<cv::Point> hull;
  cv::convexHull(*largest, hull);
  std::vector<Point2> out;
  for (const cv::Point& p : hull) out.emplace_back(p.x + 0.5, p.y + 0.5);
  return out;
}

Point2 to_image(const Vec3& drawing_point, int height) {
  return {drawing_point.x(), height - drawing_point.y()};
}

// The near (viewer-facing) half of the part's symmetry curve in the drawing, as an image
// polyline whose ends are snapped onto the outline; empty when it cannot be traced.
std::vector<Point2> midline_of(const TriMesh& m, const Plane& plane,
                               const std::vector<Point2>& outline, int height) {
  std::map<std::pair<int, int>, std::vector<std::pair<std::pair<int, int>, int>>> next;
  std::map<std::pair<int, int>, Vec3> crossing;
  auto cross = [&](int a, int b) {
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    const Vec3 pa = m.V.row(a), pb = m.V.row(b);
    const double da = plane.signed_distance(pa), db = plane.signed_distance(pb);
    crossing[key] = pa + (pb - pa) * (da / (da - db));
    return key;
  };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3 a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    if ((b - a).cross(c - a).z() <= 0) continue;  // faces away from the viewer
    std::vector<std::pair<int, int>> keys;
    for (int k = 0; k < 3; ++k) {
      const int i = m.F(f, k), j = m.F(f, (k + 1) % 3);
      const double di = plane.signed_distance(m.V.row(i)), dj = plane.signed_distance(m.V.row(j));
      if ((di < 0) != (dj < 0)) keys.push_back(cross(i, j));
    }
    if (keys.size() != 2) continue;
    next[keys[0]].push_back({keys[1], 0});
    next[keys[1]].push_back({keys[0], 0});
  }
  // The longest chain: from an end (one neighbour), walk.
  std::vector<Vec3> best;
  std::map<std::pair<int, int>, bool> seen;
  for (const auto& [start, nbrs] : next) {
    if (nbrs.size() != 1 || seen[start]) continue;
    std::vector<Vec3> chain{crossing[start]};
    seen[start] = true;
    std::pair<int, int> prev = start, cur = nbrs[0].first;
    while (!seen[cur]) {
      seen[cur] = true;
      chain.push_back(crossing[cur]);
      const auto& n = next[cur];
      const auto it =
          std::find_if(n.begin(), n.end(), [&](const auto& e) { return e.first != prev; });
      if (it == n.end()) break;
      prev = cur;
      cur = it->first;
    }
    if (chain.size() > best.size()) best = chain;
  }
  if (best.size() < 4) return {};
  std::vector<Point2> line;
  const int points = 8;
  for (int i = 0; i < points; ++i)
    line.push_back(
        to_image(best[static_cast<size_t>(i * (best.size() - 1) / (points - 1))], height));
  for (Point2* end : {&line.front(), &line.back()}) {
    double d = std::numeric_limits<double>::infinity();
    Point2 snap = *end;
    for (size_t i = 0; i < outline.size(); ++i) {
      const Point2 a = outline[i], b = outline[(i + 1) % outline.size()];
      const double t =
          std::clamp((*end - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-12), 0.0, 1.0);
      const Point2 q = a + t * (b - a);
      if ((q - *end).norm() < d) {
        d = (q - *end).norm();
        snap = q;
      }
    }
    if (d > 4.0) return {};
    *end = snap;
  }
  return line;
}

// Part order from the head outward (paper section 6's workflow), parents first.
std::vector<int> order_from(const TruthModel& model, int root) {
  const int n = static_cast<int>(model.parts.size());
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    if (const int p = model.parts[static_cast<size_t>(i)].parent; p >= 0) {
      adj[static_cast<size_t>(i)].push_back(p);
      adj[static_cast<size_t>(p)].push_back(i);
    }
  std::vector<int> order;
  std::vector<char> seen(static_cast<size_t>(n), 0);
  std::queue<int> q;
  q.push(root);
  seen[static_cast<size_t>(root)] = 1;
  while (!q.empty()) {
    const int i = q.front();
    q.pop();
    order.push_back(i);
    for (int j : adj[static_cast<size_t>(i)])
      if (!seen[static_cast<size_t>(j)]) {
        seen[static_cast<size_t>(j)] = 1;
        q.push(j);
      }
  }
  return order;
}

SymmetryAnnotation plane_annotation(const Plane& drawing_plane) {
  SymmetryAnnotation s;
  s.kind = SymmetryAnnotation::Kind::kExplicit;
  const Vec3 n = drawing_plane.normal;
  s.angle_deg = std::min(90.0, std::acos(std::clamp(n.z(), 0.0, 1.0)) * 180 / M_PI);
  const Point2 d(n.x(), -n.y());
  s.direction = d.norm() > 1e-6 ? Point2(d.normalized()) : Point2(1, 0);
  return s;
}

}  // namespace

Eigen::Vector3d ModelView::apply(const Eigen::Vector3d& p) const {
  return scale * (rotation * p) + translation;
}

TriMesh ModelView::apply(const TriMesh& m) const {
  TriMesh out = m;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) out.V.row(v) = apply(Vec3(m.V.row(v))).transpose();
  return out;
}

Plane ModelView::apply(const Plane& p) const {
  Plane out;
  out.normal = rotation * p.normal;
  out.offset = -out.normal.dot(apply(Vec3(-p.offset * p.normal)));
  if (out.normal.z() < 0) {
    out.normal = -out.normal;
    out.offset = -out.offset;
  }
  return out;
}

Eigen::Matrix3d view_rotation(double yaw_deg, double pitch_deg) {
  Eigen::Matrix3d side;  // model (x, y, z) -> drawing (-z, y, x): the +x side faces the viewer
  side << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  return (Eigen::AngleAxisd(pitch_deg * M_PI / 180, Vec3::UnitX()) *
          Eigen::AngleAxisd(yaw_deg * M_PI / 180, Vec3::UnitY()))
             .toRotationMatrix() *
         side;
}

ModelView fit_view(const TruthModel& model, const ViewSpec& v) {
  ModelView view;
  view.rotation = view_rotation(v.yaw_deg, v.pitch_deg);
  view.width = v.width;
  view.height = v.height;
  Eigen::AlignedBox3d box;
  for (Eigen::Index i = 0; i < model.whole.V.rows(); ++i)
    box.extend(view.rotation * Vec3(model.whole.V.row(i)));
  const Vec3 size = box.sizes();
  view.scale =
      std::min(v.width * (1 - 2 * v.margin) / size.x(), v.height * (1 - 2 * v.margin) / size.y());
  view.translation = Vec3(0.5 * v.width, 0.5 * v.height, 0) - view.scale * box.center();
  return view;
}

cv::Mat1i label_image(const std::vector<TriMesh>& meshes, int width, int height) {
  cv::Mat1i labels(height, width, -1);
  cv::Mat1f depth(height, width, -std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < meshes.size(); ++i)
    raster(meshes[i], static_cast<int>(i), height, labels, &depth);
  return labels;
}

cv::Mat1b silhouette(const TriMesh& mesh, int width, int height) {
  cv::Mat1i labels(height, width, -1);
  raster(mesh, 1, height, labels, nullptr);
  cv::Mat1b mask = labels > 0;
  return mask;
}

cv::Mat3b drawing(const cv::Mat1i& labels) {
  static const cv::Vec3b palette[] = {
      {90, 170, 240},  {120, 200, 120}, {200, 140, 90},  {160, 110, 220}, {80, 200, 220},
      {220, 190, 120}, {140, 140, 230}, {110, 180, 170}, {200, 120, 180}, {100, 150, 200}};
  cv::Mat3b out(labels.size(), cv::Vec3b(245, 248, 250));
  cv::Mat1b ink(labels.size(), 0);
  for (int r = 0; r < labels.rows; ++r)
    for (int c = 0; c < labels.cols; ++c) {
      const int l = labels(r, c);
      if (l >= 0) out(r, c) = palette[l % 10];
      if ((c + 1 < labels.cols && labels(r, c + 1) != l) ||
          (r + 1 < labels.rows && labels(r + 1, c) != l))
        ink(r, c) = 255;
    }
  cv::dilate(ink, ink, cv::Mat(), cv::Point(-1, -1), 1);
  out.setTo(cv::Vec3b(35, 35, 35), ink);
  return out;
}

const char* to_string(Workflow w) {
  return w == Workflow::kGivenPlanes ? "given planes" : "inherit";
}

Annotations annotate(const TruthModel& model, const ModelView& view, Workflow workflow,
                     std::vector<int>& truth_part) {
  Annotations a;
  a.width = view.width;
  a.height = view.height;
  int head = 0;
  for (size_t i = 0; i < model.parts.size(); ++i)
    if (model.parts[i].is_head) head = static_cast<int>(i);
  truth_part = workflow == Workflow::kInherit ? order_from(model, head) : order_from(model, 0);
  std::vector<int> annotated_index(model.parts.size(), -1);
  for (size_t k = 0; k < truth_part.size(); ++k)
    annotated_index[static_cast<size_t>(truth_part[k])] = static_cast<int>(k);
  for (size_t k = 0; k < truth_part.size(); ++k) {
    const TruthPart& t = model.parts[static_cast<size_t>(truth_part[k])];
    const TriMesh mesh = view.apply(t.mesh);
    const Plane plane = view.apply(t.plane);
    PartAnnotation p;
    p.name = t.name;
    p.outline = outline_of(silhouette(mesh, view.width, view.height));
    for (const auto& [x, y] : t.landmarks) {
      const Point2 u = to_image(view.apply(x), view.height),
                   w = to_image(view.apply(y), view.height);
      if (polygon::contains(p.outline, u) && polygon::contains(p.outline, w) && (u - w).norm() > 1)
        p.landmarks.push_back({u, w});
    }
    const SymmetryAnnotation given = plane_annotation(plane);
    if (workflow == Workflow::kGivenPlanes) {
      p.symmetry = given;
    } else if (k == 0) {
      p.symmetry.kind = p.landmarks.empty() ? SymmetryAnnotation::Kind::kExplicit
                                            : SymmetryAnnotation::Kind::kAuto;
      if (p.landmarks.empty()) p.symmetry = given;  // no pair to estimate from
    }
    if ((t.is_head || t.name == "body") && given.angle_deg >= 5)
      p.midline = midline_of(mesh, plane, p.outline, view.height);
    // Parents: the truth's tree, walked from the root of this workflow.
    if (k > 0) {
      int parent = t.parent;
      if (parent < 0 || annotated_index[static_cast<size_t>(parent)] > static_cast<int>(k)) {
        // The truth's child is this part's parent in an order from the head.
        for (size_t j = 0; j < k; ++j)
          if (model.parts[static_cast<size_t>(truth_part[j])].parent == truth_part[k])
            parent = truth_part[j];
      }
      p.attach_to = model.parts[static_cast<size_t>(parent)].name;
    }
    if (t.far_twin_of) p.mirror_of = t.far_twin_of;
    a.parts.push_back(p);
  }
  return a;
}

}  // namespace cs::ground_truth
