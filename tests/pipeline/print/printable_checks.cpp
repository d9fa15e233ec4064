#include "tests/pipeline/print/printable_checks.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>

#include "pipeline/export/lib3mf_handle.h"

namespace cs::printcheck {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double deg(double rad) { return rad * 180.0 / kPi; }

Eigen::Vector3d vertex(const TriangleMesh& m, int f, int k) {
  return m.V.row(m.F(f, k)).transpose();
}

// ---- 3MF --------------------------------------------------------------------------------------

std::string lib3mf_failure(const char* step, NMR::PLib3MFBase* on) {
  std::string out = std::string(step) + " failed";
  DWORD code = 0;
  LPCSTR text = nullptr;
  if (on != nullptr && NMR::lib3mf_getlasterror(on, &code, &text) == 0 && text != nullptr)
    out += std::string(": ") + text;
  return out;
}

Eigen::Matrix<double, 3, 4> build_transform(NMR::PLib3MFModelBuildItem* item) {
  Eigen::Matrix<double, 3, 4> t = Eigen::Matrix<double, 3, 4>::Identity();
  BOOL has = false;
  NMR::MODELTRANSFORM m;
  if (NMR::lib3mf_builditem_hasobjecttransform(item, &has) != 0 || !has) return t;
  if (NMR::lib3mf_builditem_getobjecttransform(item, &m) != 0) return t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = m.m_fFields[r][c];
  return t;
}

// Appends one mesh object, transformed; counts its textured faces.
std::string append_mesh(NMR::PLib3MFModelMeshObject* mesh, const Eigen::Matrix<double, 3, 4>& t,
                        Read3mf& out, long& textured) {
  DWORD nv = 0, nt = 0;
  if (NMR::lib3mf_meshobject_getvertexcount(mesh, &nv) != 0 ||
      NMR::lib3mf_meshobject_gettrianglecount(mesh, &nt) != 0)
    return lib3mf_failure("counting the mesh", mesh);
  std::vector<NMR::MODELMESHVERTEX> vertices(nv);
  std::vector<NMR::MODELMESHTRIANGLE> triangles(nt);
  if (NMR::lib3mf_meshobject_getvertices(mesh, vertices.data(), nv, nullptr) != 0 ||
      NMR::lib3mf_meshobject_gettriangleindices(mesh, triangles.data(), nt, nullptr) != 0)
    return lib3mf_failure("reading the mesh", mesh);
  const Eigen::Index v0 = out.mesh.V.rows(), f0 = out.mesh.F.rows();
  out.mesh.V.conservativeResize(v0 + nv, 3);
  out.mesh.F.conservativeResize(f0 + nt, 3);
  for (DWORD v = 0; v < nv; ++v) {
    const Eigen::Vector3d p(vertices[v].m_fPosition[0], vertices[v].m_fPosition[1],
                            vertices[v].m_fPosition[2]);
    out.mesh.V.row(v0 + v) = (t.leftCols<3>() * p + t.col(3)).transpose();
  }
  for (DWORD f = 0; f < nt; ++f)
    for (int k = 0; k < 3; ++k)
      out.mesh.F(f0 + f, k) = static_cast<int>(v0 + triangles[f].m_nIndices[k]);
  cs::Lib3mfHandle properties;
  if (NMR::lib3mf_meshobject_createpropertyhandler(mesh, properties.out()) != 0) return {};
  for (DWORD f = 0; f < nt; ++f) {
    NMR::eModelPropertyType type = NMR::MODELPROPERTYTYPE_NONE;
    NMR::lib3mf_propertyhandler_getpropertytype(properties.get(), f, &type);
    textured += type == NMR::MODELPROPERTYTYPE_TEXCOORD2D;
  }
  return {};
}

std::string read_build_items(NMR::PLib3MFModel* model, Read3mf& out) {
  cs::Lib3mfHandle items;
  if (NMR::lib3mf_model_getbuilditems(model, items.out()) != 0)
    return lib3mf_failure("listing the build items", model);
  long textured = 0;
  BOOL has = false;
  while (NMR::lib3mf_builditemiterator_movenext(items.get(), &has) == 0 && has) {
    cs::Lib3mfHandle item, object;
    if (NMR::lib3mf_builditemiterator_getcurrent(items.get(), item.out()) != 0 ||
        NMR::lib3mf_builditem_getobjectresource(item.get(), object.out()) != 0)
      return lib3mf_failure("reading a build item", items.get());
    ++out.build_items;
    BOOL is_mesh = false;
    NMR::lib3mf_object_ismeshobject(object.get(), &is_mesh);
    if (!is_mesh) return "a build item is not a mesh object (components are not read)";
    ++out.mesh_objects;
    const std::string error = append_mesh(object.get(), build_transform(item.get()), out, textured);
    if (!error.empty()) return error;
  }
  if (out.mesh.F.rows() > 0)
    out.textured_face_share =
        static_cast<double>(textured) / static_cast<double>(out.mesh.F.rows());
  return {};
}

void read_textures(NMR::PLib3MFModel* model, Read3mf& out) {
  cs::Lib3mfHandle textures;
  if (NMR::lib3mf_model_get2dtextures(model, textures.out()) != 0) return;
  BOOL has = false;
  while (NMR::lib3mf_resourceiterator_movenext(textures.get(), &has) == 0 && has) {
    if (++out.textures > 1) continue;
    cs::Lib3mfHandle texture, attachment;
    ULONG64 size = 0;
    if (NMR::lib3mf_resourceiterator_getcurrent(textures.get(), texture.out()) != 0 ||
        NMR::lib3mf_texture2d_getattachment(texture.get(), attachment.out()) != 0 ||
        NMR::lib3mf_attachment_getstreamsize(attachment.get(), &size) != 0 || size == 0)
      continue;
    std::vector<BYTE> bytes(size);
    if (NMR::lib3mf_attachment_writetobuffer(attachment.get(), bytes.data(), size) != 0) continue;
    const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    out.texture_width = image.cols;
    out.texture_height = image.rows;
  }
}

// ---- Polygons ---------------------------------------------------------------------------------

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signed_area(const Polygon2& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
  return a / 2;
}

// Counter-clockwise convex hull (cv::convexHull on points relative to `origin`).
Polygon2 convex_hull(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& origin) {
  std::vector<cv::Point2f> in;
  in.reserve(points.size());
  for (const auto& p : points)
    in.emplace_back(static_cast<float>(p.x() - origin.x()), static_cast<float>(p.y() - origin.y()));
  std::vector<cv::Point2f> hull;
  if (in.size() >= 3) cv::convexHull(in, hull);
  if (in.size() < 3) hull = in;
  Polygon2 out;
  for (const auto& h : hull) out.emplace_back(h.x + origin.x(), h.y + origin.y());
  if (out.size() >= 3 && signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                   const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double l2 = e.squaredNorm();
  if (l2 <= 0) return a;
  return a + std::clamp((p - a).dot(e) / l2, 0.0, 1.0) * e;
}

// Signed distance of `c` to the boundary of the counter-clockwise hull (positive inside) and the
// closest boundary point. Hulls of fewer than 3 points have no inside.
struct HullDistance {
  double margin = -kInf;
  Eigen::Vector2d closest = Eigen::Vector2d::Zero();
};
HullDistance hull_distance(const Polygon2& hull, const Eigen::Vector2d& c) {
  HullDistance out;
  if (hull.empty()) return out;
  double best = kInf;
  bool inside = hull.size() >= 3;
  const std::size_t n = hull.size() == 1 ? 1 : hull.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d q = closest_on_segment(c, a, b);
    if ((c - q).norm() < best) {
      best = (c - q).norm();
      out.closest = q;
    }
    if (hull.size() >= 3 && cross2(b - a, c - a) < 0) inside = false;
  }
  out.margin = inside ? best : -best;
  return out;
}

// Distance from p to a triangle in the plane (0 inside).
double distance_to_triangle(const Eigen::Vector2d& p, const Polygon2& t) {
  const double s0 = cross2(t[1] - t[0], p - t[0]), s1 = cross2(t[2] - t[1], p - t[1]),
               s2 = cross2(t[0] - t[2], p - t[2]);
  if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return 0.0;
  double best = kInf;
  for (int k = 0; k < 3; ++k)
    best = std::min(best, (p - closest_on_segment(p, t[k], t[(k + 1) % 3])).norm());
  return best;
}

// ---- Standing ---------------------------------------------------------------------------------

std::vector<int> contact_set(const Eigen::MatrixX3d& P, double tol) {
  const double zmin = P.col(2).minCoeff();
  std::vector<int> out;
  for (Eigen::Index v = 0; v < P.rows(); ++v)
    if (P(v, 2) <= zmin + tol) out.push_back(static_cast<int>(v));
  return out;
}

Polygon2 contact_hull(const Eigen::MatrixX3d& P, const std::vector<int>& contact,
                      const Eigen::Vector2d& origin) {
  std::vector<Eigen::Vector2d> xy;
  for (int v : contact) xy.emplace_back(P(v, 0), P(v, 1));
  return convex_hull(xy, origin);
}

double plane_tilt_deg(const Eigen::MatrixX3d& P, const std::vector<int>& contact) {
  if (contact.size() < 3) return kNaN;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int v : contact) mean += P.row(v).transpose();
  mean /= static_cast<double>(contact.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int v : contact) {
    const Eigen::Vector3d d = P.row(v).transpose() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d ev = eig.eigenvalues();             // ascending
  if (ev(1) <= 1e-9 * std::max(ev(2), 1e-12)) return kNaN;  // collinear
  return deg(std::acos(std::min(1.0, std::abs(eig.eigenvectors().col(0).z()))));
}

// One quasi-static roll about the support boundary point nearest the COM: the smallest rotation
// that brings another vertex onto the plate. False when nothing can come down (no hull).
bool roll_once(Eigen::MatrixX3d& P, Eigen::Vector3d& com, Eigen::Matrix3d& R,
               const std::vector<int>& contact, const Eigen::Vector2d& q) {
  const double zmin = P.col(2).minCoeff();
  const Eigen::Vector2d d2 = (com.head<2>() - q).normalized();
  const Eigen::Vector3d d(d2.x(), d2.y(), 0), axis(-d2.y(), d2.x(), 0), pivot(q.x(), q.y(), zmin);
  std::vector<char> touching(static_cast<std::size_t>(P.rows()), 0);
  for (int v : contact) touching[static_cast<std::size_t>(v)] = 1;
  double theta = kInf;
  for (Eigen::Index v = 0; v < P.rows(); ++v) {
    if (touching[static_cast<std::size_t>(v)]) continue;
    const Eigen::Vector3d r = P.row(v).transpose() - pivot;
    const double s = d.dot(r);
    if (s > 1e-12) theta = std::min(theta, std::atan2(r.z(), s));
  }
  if (!std::isfinite(theta)) return false;
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
  P = ((P.rowwise() - pivot.transpose()) * rot.transpose()).rowwise() + pivot.transpose();
  com = rot * (com - pivot) + pivot;
  R = rot * R;
  return true;
}

double tipping_deg(double margin, double height) {
  return deg(std::atan2(margin, std::max(height, 1e-12)));
}

void settle(const TriangleMesh& mesh, const StandCheckOptions& options, StandCheck& out) {
  Eigen::MatrixX3d P = mesh.V;
  Eigen::Vector3d com = out.mass.com;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (out.rolls = 0; out.rolls <= options.max_rolls; ++out.rolls) {
    const std::vector<int> contact = contact_set(P, options.contact_tol_mm);
    const Polygon2 hull = contact_hull(P, contact, com.head<2>());
    const HullDistance h = hull_distance(hull, com.head<2>());
    const double height = com.z() - P.col(2).minCoeff();
    if (h.margin > 1e-9 || (com.head<2>() - h.closest).norm() < 1e-12) {
      out.settled = true;
      out.rest_tipping_angle_deg = tipping_deg(h.margin, height);
      break;
    }
    if (!roll_once(P, com, R, contact, h.closest)) break;
  }
  out.rest_tilt_deg = deg(std::acos(std::clamp(R(2, 2), -1.0, 1.0)));
}

double face_projected_area(const TriangleMesh& m, int f) {
  const Eigen::Vector3d a = vertex(m, f, 0), b = vertex(m, f, 1), c = vertex(m, f, 2);
  return std::abs(cross2((b - a).head<2>(), (c - a).head<2>())) / 2;
}

// Outward normal (not normalised) of face f; `sign` is -1 for inward-wound meshes.
Eigen::Vector3d face_normal(const TriangleMesh& m, int f, double sign) {
  const Eigen::Vector3d a = vertex(m, f, 0), b = vertex(m, f, 1), c = vertex(m, f, 2);
  return sign * (b - a).cross(c - a);
}

double winding_sign(const TriangleMesh& m) { return mass_properties(m).volume_mm3 < 0 ? -1 : 1; }

Polygon2 face_xy(const TriangleMesh& m, int f) {
  Polygon2 t;
  for (int k = 0; k < 3; ++k) t.push_back(vertex(m, f, k).head<2>());
  return t;
}

// ---- Ray casting ------------------------------------------------------------------------------

class Bvh {
 public:
  explicit Bvh(const TriangleMesh& mesh) : mesh_(mesh) {
    const int n = static_cast<int>(mesh.F.rows());
    order_.resize(static_cast<std::size_t>(n));
    std::iota(order_.begin(), order_.end(), 0);
    centroids_.resize(n, 3);
    for (int f = 0; f < n; ++f)
      centroids_.row(f) =
          ((vertex(mesh, f, 0) + vertex(mesh, f, 1) + vertex(mesh, f, 2)) / 3).transpose();
    if (n > 0) build(0, n);
  }

  // Distance along the unit direction `d` from `o` to the first face other than `skip`.
  double first_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int skip) const {
    double best = kInf;
    if (nodes_.empty()) return best;
    const Eigen::Vector3d inv = d.cwiseInverse();
    std::vector<int> stack = {0};
    while (!stack.empty()) {
      const Node& node = nodes_[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      if (!hits_box(node.box, o, inv, best)) continue;
      if (node.left < 0) {
        for (int i = node.first; i < node.first + node.count; ++i) {
          const int f = order_[static_cast<std::size_t>(i)];
          if (f != skip) best = std::min(best, hit_triangle(f, o, d));
        }
      } else {
        stack.push_back(node.left);
        stack.push_back(node.right);
      }
    }
    return best;
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1, first = 0, count = 0;
  };

  int build(int begin, int end) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box, centres;
    for (int i = begin; i < end; ++i) {
      const int f = order_[static_cast<std::size_t>(i)];
      for (int k = 0; k < 3; ++k) box.extend(vertex(mesh_, f, k));
      centres.extend(centroids_.row(f).transpose());
    }
    nodes_[static_cast<std::size_t>(index)].box = box;
    if (end - begin <= 8) {
      nodes_[static_cast<std::size_t>(index)].first = begin;
      nodes_[static_cast<std::size_t>(index)].count = end - begin;
      return index;
    }
    int axis = 0;
    centres.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) { return centroids_(a, axis) < centroids_(b, axis); });
    const int left = build(begin, mid);
    const int right = build(mid, end);
    nodes_[static_cast<std::size_t>(index)].left = left;
    nodes_[static_cast<std::size_t>(index)].right = right;
    return index;
  }

  static bool hits_box(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& inv, double t_max) {
    double t0 = 0, t1 = t_max;
    for (int k = 0; k < 3; ++k) {
      double a = (box.min()(k) - o(k)) * inv(k), b = (box.max()(k) - o(k)) * inv(k);
      if (std::isnan(a) || std::isnan(b)) continue;  // 0 * inf: the ray lies in the slab plane
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return true;
  }

  // Möller–Trumbore; edges count as inside, so that a ray through a shared edge hits.
  double hit_triangle(int f, const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d a = vertex(mesh_, f, 0);
    const Eigen::Vector3d e1 = vertex(mesh_, f, 1) - a, e2 = vertex(mesh_, f, 2) - a;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14 * e1.norm() * e2.norm()) return kInf;
    const Eigen::Vector3d s = o - a;
    const double u = s.dot(p) / det;
    if (u < -1e-9 || u > 1 + 1e-9) return kInf;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < -1e-9 || u + v > 1 + 1e-9) return kInf;
    const double t = e2.dot(q) / det;
    return t > 1e-9 ? t : kInf;
  }

  const TriangleMesh& mesh_;
  std::vector<int> order_;
  Eigen::MatrixX3d centroids_;
  std::vector<Node> nodes_;
};

// Area-weighted quantile of the thickness over the faces with `use[f]`.
double area_quantile(const std::vector<double>& th, const std::vector<double>& area,
                     const std::vector<char>& use, double q) {
  std::vector<int> idx;
  double total = 0;
  for (std::size_t f = 0; f < th.size(); ++f)
    if (use[f] && !std::isnan(th[f])) {
      idx.push_back(static_cast<int>(f));
      total += area[f];
    }
  if (idx.empty()) return kNaN;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return th[static_cast<std::size_t>(a)] < th[static_cast<std::size_t>(b)];
  });
  double acc = 0;
  for (int f : idx) {
    acc += area[static_cast<std::size_t>(f)];
    if (acc >= q * total) return th[static_cast<std::size_t>(f)];
  }
  return th[static_cast<std::size_t>(idx.back())];
}

double area_share(const std::vector<double>& th, const std::vector<double>& area,
                  const std::vector<char>& use, double below) {
  double total = 0, thin = 0;
  for (std::size_t f = 0; f < th.size(); ++f) {
    if (!use[f] || std::isnan(th[f])) continue;
    total += area[f];
    if (th[f] < below) thin += area[f];
  }
  return total > 0 ? thin / total : 0.0;
}

// Connected patches of the faces with `thin[f]` (sharing a vertex): the largest one's area and
// area-weighted centre.
std::pair<double, Eigen::Vector3d> largest_patch(const TriangleMesh& m,
                                                 const std::vector<char>& thin,
                                                 const std::vector<double>& area) {
  std::vector<int> parent(static_cast<std::size_t>(m.V.rows()));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v)
      v = parent[static_cast<std::size_t>(v)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    return v;
  };
  for (int f = 0; f < m.F.rows(); ++f)
    if (thin[static_cast<std::size_t>(f)])
      for (int k = 1; k < 3; ++k)
        parent[static_cast<std::size_t>(find(m.F(f, k)))] = find(m.F(f, 0));
  std::vector<double> sum(parent.size(), 0.0);
  std::vector<Eigen::Vector3d> centre(parent.size(), Eigen::Vector3d::Zero());
  for (int f = 0; f < m.F.rows(); ++f) {
    const std::size_t i = static_cast<std::size_t>(f);
    if (!thin[i]) continue;
    const std::size_t root = static_cast<std::size_t>(find(m.F(f, 0)));
    sum[root] += area[i];
    centre[root] += area[i] * (vertex(m, f, 0) + vertex(m, f, 1) + vertex(m, f, 2)) / 3;
  }
  const auto best = std::max_element(sum.begin(), sum.end());
  if (best == sum.end() || *best <= 0) return {0.0, Eigen::Vector3d::Zero()};
  const std::size_t root = static_cast<std::size_t>(best - sum.begin());
  return {*best, centre[root] / *best};
}

// ---- G-code -----------------------------------------------------------------------------------

double number_after(std::string_view s, std::size_t pos) {
  double v = 0;
  while (pos < s.size() && s[pos] == ' ') ++pos;
  if (pos < s.size() && s[pos] == '+') ++pos;
  std::from_chars(s.data() + pos, s.data() + s.size(), v);
  return v;
}

struct GcodeState {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double e = 0, layer_z = kNaN, width = 0.45;
  bool relative_e = false, relative_xyz = false;
  std::string type;
};

void parse_comment(std::string_view c, GcodeState& s) {
  if (c.rfind(";TYPE:", 0) == 0) s.type = std::string(c.substr(6));
  if (c.rfind(";WIDTH:", 0) == 0) s.width = number_after(c, 7);
  if (c.rfind(";Z:", 0) == 0) s.layer_z = number_after(c, 3);
  while (!s.type.empty() && (s.type.back() == '\r' || s.type.back() == ' ')) s.type.pop_back();
}

void parse_move(std::string_view line, bool g92, GcodeState& s, Gcode& out) {
  Eigen::Vector3d next = s.pos;
  double e = kNaN;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (i > 0 && line[i - 1] != ' ') continue;
    const int axis = c == 'X' ? 0 : c == 'Y' ? 1 : c == 'Z' ? 2 : -1;
    if (axis >= 0)
      next(axis) = (s.relative_xyz && !g92 ? s.pos(axis) : 0) + number_after(line, i + 1);
    if (c == 'E') e = number_after(line, i + 1);
  }
  if (g92) {
    if (!std::isnan(e)) s.e = e;
    return;
  }
  double de = 0;
  if (!std::isnan(e)) {
    de = s.relative_e ? e : e - s.e;
    if (!s.relative_e) s.e = e;
  }
  if (de > 1e-9 && (next.head<2>() - s.pos.head<2>()).norm() > 1e-9) {
    Extrusion x;
    x.a = s.pos.head<2>();
    x.b = next.head<2>();
    x.z = std::isnan(s.layer_z) ? next.z() : s.layer_z;
    x.width = s.width;
    x.type = s.type;
    x.support = s.type.rfind("Support material", 0) == 0;
    out.extrusions.push_back(x);
  }
  s.pos = next;
}

void parse_line(std::string_view line, GcodeState& s, Gcode& out) {
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  if (line.empty()) return;
  if (line.front() == ';') return parse_comment(line, s);
  line = line.substr(0, line.find(';'));
  const std::string_view word = line.substr(0, line.find(' '));
  if (word == "M82") s.relative_e = false;
  if (word == "M83") s.relative_e = true;
  if (word == "G90") s.relative_xyz = false;
  if (word == "G91") s.relative_xyz = true;
  if (word == "G0" || word == "G1" || word == "G2" || word == "G3" || word == "G92")
    parse_move(line, word == "G92", s, out);
}

double first_layer_z_of(const Gcode& g) {
  double z = kInf;
  for (const auto& x : g.extrusions)
    if (!x.type.empty() && x.type != "Custom") z = std::min(z, x.z);
  if (!std::isfinite(z))
    for (const auto& x : g.extrusions) z = std::min(z, x.z);
  return std::isfinite(z) ? z : 0.0;
}

// A raster of the plate under a set of polygons, `cell` mm per pixel, 1 mm margin.
struct PlateGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double cell = 0.1;
  cv::Mat region;  // CV_8U, 255 inside

  static constexpr int kShift = 4;
  cv::Point to_px(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d q = (p - origin) / cell * (1 << kShift);
    return {static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y()))};
  }
  bool inside(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d q = (p - origin) / cell;
    const int x = static_cast<int>(std::lround(q.x())), y = static_cast<int>(std::lround(q.y()));
    return x >= 0 && y >= 0 && x < region.cols && y < region.rows && region.at<uchar>(y, x) != 0;
  }
};

PlateGrid make_grid(const std::vector<Polygon2>& region, double cell) {
  PlateGrid g;
  g.cell = cell;
  Eigen::AlignedBox2d box;
  for (const auto& poly : region)
    for (const auto& p : poly) box.extend(p);
  if (box.isEmpty()) {
    g.region = cv::Mat::zeros(1, 1, CV_8U);
    return g;
  }
  g.origin = box.min() - Eigen::Vector2d(1, 1);
  const Eigen::Vector2d size = box.sizes() + Eigen::Vector2d(2, 2);
  g.region = cv::Mat::zeros(static_cast<int>(std::ceil(size.y() / cell)) + 1,
                            static_cast<int>(std::ceil(size.x() / cell)) + 1, CV_8U);
  for (const auto& poly : region) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(g.to_px(p));
    if (pts.size() >= 3)
      cv::fillPoly(g.region, std::vector<std::vector<cv::Point>>{pts}, 255, cv::LINE_8,
                   PlateGrid::kShift);
  }
  return g;
}

void draw_bead(const PlateGrid& g, cv::Mat& mask, const Extrusion& x) {
  const double r = x.width / 2;
  const Eigen::Vector2d e = x.b - x.a;
  const int radius = static_cast<int>(std::lround(r / g.cell * (1 << PlateGrid::kShift)));
  cv::circle(mask, g.to_px(x.a), radius, 255, cv::FILLED, cv::LINE_8, PlateGrid::kShift);
  cv::circle(mask, g.to_px(x.b), radius, 255, cv::FILLED, cv::LINE_8, PlateGrid::kShift);
  if (e.norm() <= 0) return;
  const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized() * r;
  const cv::Point quad[4] = {g.to_px(x.a + n), g.to_px(x.b + n), g.to_px(x.b - n),
                             g.to_px(x.a - n)};
  cv::fillConvexPoly(mask, quad, 4, 255, cv::LINE_8, PlateGrid::kShift);
}

}  // namespace

// ---- Public -----------------------------------------------------------------------------------

Read3mf read_3mf_mesh(const std::filesystem::path& file) {
  Read3mf out;
  out.mesh.V.resize(0, 3);
  out.mesh.F.resize(0, 3);
  const auto fail = [&](std::string why) {
    out.error = file.string() + ": " + why;
    return out;
  };
  cs::Lib3mfHandle model, reader;
  if (NMR::lib3mf_createmodel(model.out()) != 0) return fail("lib3mf: no model");
  if (NMR::lib3mf_model_queryreader(model.get(), "3mf", reader.out()) != 0)
    return fail(lib3mf_failure("creating the reader", model.get()));
  if (NMR::lib3mf_reader_readfromfileutf8(reader.get(), file.c_str()) != 0)
    return fail(lib3mf_failure("reading", reader.get()));
  DWORD unit = 0;
  NMR::lib3mf_model_getunit(model.get(), &unit);
  out.millimetres = unit == static_cast<DWORD>(NMR::MODELUNIT_MILLIMETER);
  if (std::string error = read_build_items(model.get(), out); !error.empty()) return fail(error);
  read_textures(model.get(), out);
  if (out.mesh.F.rows() == 0) return fail("no triangles");
  return out;
}

MassProperties mass_properties(const TriangleMesh& m) {
  MassProperties out;
  if (m.V.rows() == 0) return out;
  const Eigen::Vector3d o = m.V.colwise().mean().transpose();
  double vol6 = 0;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = vertex(m, f, 0) - o, b = vertex(m, f, 1) - o, c = vertex(m, f, 2) - o;
    const double v = a.dot(b.cross(c));
    vol6 += v;
    acc += v * (a + b + c);
  }
  out.volume_mm3 = vol6 / 6;
  out.com = vol6 != 0 ? Eigen::Vector3d(o + acc / (4 * vol6)) : o;
  return out;
}

StandCheck stand_check(const TriangleMesh& mesh, const StandCheckOptions& options) {
  StandCheck out;
  if (mesh.V.rows() == 0 || mesh.F.rows() == 0) return out;
  out.mass = mass_properties(mesh);
  out.min_z = mesh.V.col(2).minCoeff();
  out.max_z = mesh.V.col(2).maxCoeff();
  const std::vector<int> contact = contact_set(mesh.V, options.contact_tol_mm);
  out.contact_vertices = static_cast<int>(contact.size());
  out.support_hull = contact_hull(mesh.V, contact, out.mass.com.head<2>());
  out.hull_area_mm2 = out.support_hull.size() >= 3 ? polygon_area(out.support_hull) : 0.0;
  for (const auto& t : contact_triangles(mesh, options.contact_tol_mm))
    out.contact_area_mm2 += polygon_area(t);
  out.plane_tilt_deg = plane_tilt_deg(mesh.V, contact);
  out.com_height_mm = out.mass.com.z() - out.min_z;
  const HullDistance h = hull_distance(out.support_hull, out.mass.com.head<2>());
  out.com_margin_mm = h.margin;
  out.com_inside = h.margin > 0;
  out.tipping_angle_deg = tipping_deg(h.margin, out.com_height_mm);
  settle(mesh, options, out);
  return out;
}

std::vector<Polygon2> contact_triangles(const TriangleMesh& mesh, double tol_mm) {
  std::vector<Polygon2> out;
  if (mesh.V.rows() == 0) return out;
  const double zmin = mesh.V.col(2).minCoeff(), sign = winding_sign(mesh);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    bool low = true;
    for (int k = 0; k < 3; ++k) low &= vertex(mesh, f, k).z() <= zmin + tol_mm;
    if (low && face_normal(mesh, f, sign).z() < 0 && face_projected_area(mesh, f) > 0)
      out.push_back(face_xy(mesh, f));
  }
  return out;
}

std::vector<Polygon2> low_underside(const TriangleMesh& mesh, double band_mm) {
  std::vector<Polygon2> out;
  if (mesh.V.rows() == 0) return out;
  const double zmin = mesh.V.col(2).minCoeff(), sign = winding_sign(mesh);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    bool low = true;
    for (int k = 0; k < 3; ++k) low &= vertex(mesh, f, k).z() <= zmin + band_mm;
    const Eigen::Vector3d n = face_normal(mesh, f, sign);
    if (low && n.norm() > 0 && n.z() < -0.5 * n.norm()) out.push_back(face_xy(mesh, f));
  }
  return out;
}

std::vector<Polygon2> hovering_underside(const TriangleMesh& mesh, double band_mm, double rim_mm) {
  std::vector<Polygon2> out;
  if (mesh.V.rows() == 0) return out;
  const std::vector<Polygon2> contact = contact_triangles(mesh);
  const double zmin = mesh.V.col(2).minCoeff(), sign = winding_sign(mesh);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d n = face_normal(mesh, f, sign);
    bool low = true, on_plate = true, near_contact = false;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = vertex(mesh, f, k);
      low &= p.z() <= zmin + band_mm;
      on_plate &= p.z() <= zmin + 0.05;
      for (const auto& t : contact)
        if (!near_contact) near_contact = distance_to_triangle(p.head<2>(), t) < rim_mm;
    }
    if (low && !on_plate && !near_contact && n.norm() > 0 && n.z() < -0.5 * n.norm())
      out.push_back(face_xy(mesh, f));
  }
  return out;
}

std::vector<double> face_thickness(const TriangleMesh& mesh) {
  std::vector<double> out(static_cast<std::size_t>(mesh.F.rows()), kNaN);
  const Bvh bvh(mesh);
  const double sign = winding_sign(mesh);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d n = face_normal(mesh, f, sign);
    if (n.norm() <= 0) continue;
    const Eigen::Vector3d c = (vertex(mesh, f, 0) + vertex(mesh, f, 1) + vertex(mesh, f, 2)) / 3;
    out[static_cast<std::size_t>(f)] = bvh.first_hit(c, -n.normalized(), f);
  }
  return out;
}

WallCheck wall_check(const TriangleMesh& mesh, double min_mm) {
  WallCheck out;
  out.faces = static_cast<int>(mesh.F.rows());
  if (out.faces == 0) return out;
  const std::vector<double> th = face_thickness(mesh);
  const double zmin = mesh.V.col(2).minCoeff();
  std::vector<double> area(th.size());
  std::vector<char> all(th.size(), 1), free(th.size(), 1), hit(th.size(), 1);
  double missed = 0;
  out.thinnest_mm = kInf;
  for (int f = 0; f < out.faces; ++f) {
    const std::size_t i = static_cast<std::size_t>(f);
    area[i] = face_normal(mesh, f, 1).norm() / 2;
    out.area_mm2 += area[i];
    bool on_plate = true;
    for (int k = 0; k < 3; ++k) on_plate &= vertex(mesh, f, k).z() <= zmin + 0.05;
    free[i] = !on_plate;
    if (std::isinf(th[i])) missed += area[i];
    if (th[i] < out.thinnest_mm) {
      out.thinnest_mm = th[i];
      out.thinnest_at = (vertex(mesh, f, 0) + vertex(mesh, f, 1) + vertex(mesh, f, 2)) / 3;
    }
  }
  out.miss_share = out.area_mm2 > 0 ? missed / out.area_mm2 : 0;
  out.thin_share = area_share(th, area, all, min_mm);
  out.thin_share_free = area_share(th, area, free, min_mm);
  out.below_95_share = area_share(th, area, all, 0.95 * min_mm);
  out.p1_mm = area_quantile(th, area, all, 0.01);
  out.p1_free_mm = area_quantile(th, area, free, 0.01);
  out.median_mm = area_quantile(th, area, all, 0.5);
  std::vector<char> thin(th.size(), 0);
  for (std::size_t i = 0; i < th.size(); ++i) thin[i] = free[i] && th[i] < min_mm;
  std::tie(out.largest_thin_patch_mm2, out.largest_thin_patch_at) = largest_patch(mesh, thin, area);
  return out;
}

Gcode parse_gcode(std::string_view text) {
  Gcode out;
  GcodeState state;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    parse_line(line, state, out);
    ++out.lines;
    start = end + 1;
  }
  out.first_layer_z = first_layer_z_of(out);
  return out;
}

Gcode read_gcode(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    Gcode out;
    out.error = file.string() + ": cannot be read";
    return out;
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Gcode out = parse_gcode(text);
  if (out.extrusions.empty()) out.error = file.string() + ": no extrusion moves";
  return out;
}

Coverage first_layer_coverage(const Gcode& gcode, const std::vector<Polygon2>& region,
                              double cell_mm) {
  Coverage out;
  const PlateGrid g = make_grid(region, cell_mm);
  cv::Mat beads = cv::Mat::zeros(g.region.size(), CV_8U);
  for (const auto& x : gcode.extrusions) {
    if (x.support || x.type == "Custom" || std::abs(x.z - gcode.first_layer_z) > 1e-4) continue;
    draw_bead(g, beads, x);
    ++out.moves;
  }
  cv::Mat both;
  cv::bitwise_and(beads, g.region, both);
  for (const auto& poly : region) out.region_mm2 += polygon_area(poly);
  const int cells = cv::countNonZero(g.region);
  out.share = cells > 0 ? static_cast<double>(cv::countNonZero(both)) / cells : 0.0;
  out.covered_mm2 = out.share * out.region_mm2;
  return out;
}

SupportOver support_over_region(const Gcode& gcode, const std::vector<Polygon2>& region,
                                double up_to_z_mm, double erode_mm, double cell_mm) {
  SupportOver out;
  PlateGrid g = make_grid(region, cell_mm);
  const int r = static_cast<int>(std::ceil(erode_mm / cell_mm));
  if (r > 0)
    cv::erode(g.region, g.region,
              cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  for (const auto& x : gcode.extrusions) {
    if (!x.support || x.z > up_to_z_mm + 1e-6) continue;
    const double length = (x.b - x.a).norm();
    out.support_total_mm += length;
    const int samples = std::max(1, static_cast<int>(std::ceil(length / (cell_mm / 2))));
    int over = 0;
    for (int i = 0; i <= samples; ++i) {
      const Eigen::Vector2d p = x.a + (x.b - x.a) * (static_cast<double>(i) / samples);
      if (!g.inside(p)) continue;
      if (over++ == 0 && out.moves == 0) out.first_at = p;
    }
    if (over == 0) continue;
    ++out.moves;
    out.length_mm += length * over / (samples + 1);
  }
  return out;
}

double polygon_area(const Polygon2& polygon) { return std::abs(signed_area(polygon)); }

CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  return r;
}

std::string find_prusa_slicer() {
  if (const char* env = std::getenv("CS_PRUSA_SLICER"); env != nullptr && *env != 0)
    return ::access(env, X_OK) == 0 ? env : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string candidate = dirs.substr(start, end - start) + "/prusa-slicer";
    if (end > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return {};
}

CommandResult prusa_info(const std::string& slicer, const std::filesystem::path& model) {
  return run_command("env -u DISPLAY -u WAYLAND_DISPLAY '" + slicer + "' --info '" +
                     model.string() + "'");
}

double prusa_info_value(const std::string& info, const std::string& key) {
  const std::string needle = key + " = ";
  const std::size_t at = info.find(needle);
  if (at == std::string::npos) return kNaN;
  return std::strtod(info.c_str() + at + needle.size(), nullptr);
}

CommandResult prusa_slice_with_supports(const std::string& slicer,
                                        const std::filesystem::path& model,
                                        const std::filesystem::path& profile_ini,
                                        const std::filesystem::path& gcode) {
  return run_command("env -u DISPLAY -u WAYLAND_DISPLAY timeout 300 '" + slicer +
                     "' --export-gcode --dont-arrange --support-material --support-material-auto"
                     " --support-material-extruder 0 --support-material-interface-extruder 0"
                     " --load '" +
                     profile_ini.string() + "' --output '" + gcode.string() + "' '" +
                     model.string() + "'");
}

}  // namespace cs::printcheck
