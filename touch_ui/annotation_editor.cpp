#include "touch_ui/annotation_editor.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/core/polygon.h"
#include "pipeline/io/atomic_file.h"

namespace cs::ui {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Rounded to a decimal step (0.01, 0.1): divides by the integer inverse so that the result is
// the double nearest the decimal, which the writer prints in its shortest form.
double round_to(double x, double step) {
  const double inverse = std::round(1.0 / step);
  return std::round(x * inverse) / inverse;
}
Point2 round_point(const Point2& p) { return {round_to(p.x(), 0.01), round_to(p.y(), 0.01)}; }

// Consecutive points closer than `gap` merged (also across the closing edge when `closed`).
std::vector<Point2> merge_close(const std::vector<Point2>& pts, double gap, bool closed) {
  std::vector<Point2> out;
  for (const Point2& p : pts) {
    if (!p.allFinite()) continue;
    if (out.empty() || (p - out.back()).norm() >= gap) out.push_back(p);
  }
  if (closed)
    while (out.size() > 1 && (out.front() - out.back()).norm() < gap) out.pop_back();
  return out;
}

std::vector<Point2> simplify_closed(const std::vector<Point2>& pts, double tolerance) {
  std::vector<cv::Point2f> in, out;
  in.reserve(pts.size());
  for (const Point2& p : pts) in.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  cv::approxPolyDP(in, out, tolerance, true);
  std::vector<Point2> res;
  res.reserve(out.size());
  for (const auto& p : out) res.emplace_back(p.x, p.y);
  return res;
}

std::optional<Point2> segment_intersection(const Point2& a, const Point2& b, const Point2& c,
                                           const Point2& d) {
  const Point2 r = b - a, s = d - c;
  const double den = r.x() * s.y() - r.y() * s.x();
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Point2 ac = c - a;
  const double t = (ac.x() * s.y() - ac.y() * s.x()) / den;
  return a + std::clamp(t, 0.0, 1.0) * r;
}

// Cuts the loops a self-crossing trace makes, keeping the largest piece each time. Returns the
// total area cut away.
double cut_loops(std::vector<Point2>& poly) {
  double cut = 0;
  for (int guard = 0; guard < 256 && poly.size() >= 3; ++guard) {
    const auto hit = polygon::find_self_intersection(poly);
    if (!hit) break;
    const int n = static_cast<int>(poly.size());
    const int i = hit->first, j = hit->second;
    const Point2 x = segment_intersection(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])
                         .value_or(poly[(i + 1) % n]);
    std::vector<Point2> a{x}, b{x};
    for (int k = i + 1; k <= j; ++k) a.push_back(poly[k]);
    for (int k = j + 1; k < n + i + 1; ++k) b.push_back(poly[k % n]);
    a = merge_close(a, 1e-6, true);
    b = merge_close(b, 1e-6, true);
    const double area_a = a.size() >= 3 ? std::abs(polygon::signed_area(a)) : 0.0;
    const double area_b = b.size() >= 3 ? std::abs(polygon::signed_area(b)) : 0.0;
    if (area_a >= area_b) {
      cut += area_b;
      poly = std::move(a);
    } else {
      cut += area_a;
      poly = std::move(b);
    }
  }
  return cut;
}

Point2 nearest_on_polygon(const std::vector<Point2>& poly, const Point2& p, double* dist) {
  Point2 best = poly.empty() ? p : poly[0];
  double best_d = std::numeric_limits<double>::infinity();
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Point2 a = poly[i], b = poly[(i + 1) % n];
    const Point2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Point2 q = a + t * ab;
    const double d = (q - p).norm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  if (dist) *dist = best_d;
  return best;
}

std::vector<Point2> resample_open(const std::vector<Point2>& pts, int count) {
  std::vector<double> s{0.0};
  for (size_t i = 1; i < pts.size(); ++i) s.push_back(s.back() + (pts[i] - pts[i - 1]).norm());
  std::vector<Point2> out;
  size_t seg = 1;
  for (int k = 0; k < count; ++k) {
    const double target = s.back() * k / (count - 1);
    while (seg + 1 < pts.size() && s[seg] < target) ++seg;
    const double len = s[seg] - s[seg - 1];
    const double t = len > 0 ? std::clamp((target - s[seg - 1]) / len, 0.0, 1.0) : 0.0;
    out.push_back(pts[seg - 1] + t * (pts[seg] - pts[seg - 1]));
  }
  out.front() = pts.front();
  out.back() = pts.back();
  return out;
}

std::string outline_problem_for_child(const std::string& name, const std::vector<Point2>& outline) {
  if (outline.empty()) return "Trace around the " + name + " with your finger.";
  return "The " + name + "'s outline needs tracing again.";
}

}  // namespace

SymmetryAnnotation plane_from_drag(const Point2& start, const Point2& end, double radius,
                                   double max_angle_deg) {
  SymmetryAnnotation s;
  const Point2 d = end - start;
  const double length = d.norm();
  if (!(length > 0) || !(radius > 0)) return s;  // absent
  s.kind = SymmetryAnnotation::Kind::kExplicit;
  const Point2 unit = d / length;
  s.direction = Point2(round_to(unit.x(), 1e-4), round_to(unit.y(), 1e-4));
  if (s.direction.squaredNorm() == 0) s.direction = unit;
  const double max_sin = std::sin(max_angle_deg * kPi / 180.0);
  const double angle = std::asin(std::min(length / radius, max_sin)) * 180.0 / kPi;
  s.angle_deg = std::min(max_angle_deg, round_to(angle, 0.1));
  return s;
}

std::vector<Point2> close_stroke(const std::vector<Point2>& stroke) {
  std::vector<Point2> pts;
  for (const Point2& p : stroke)
    if (p.allFinite()) pts.push_back(p);
  const int n = static_cast<int>(pts.size());
  if (n < 8) return pts;
  std::vector<double> s{0.0};
  for (int i = 1; i < n; ++i) s.push_back(s.back() + (pts[i] - pts[i - 1]).norm());
  const double third = s.back() / 3;
  Eigen::Vector2d lo = pts[0], hi = pts[0];
  for (const Point2& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double ends = (pts.back() - pts.front()).norm();
  double best = std::numeric_limits<double>::infinity();
  int best_i = 0, best_j = n - 1;
  for (int i = 0; i < n && s[i] <= third; ++i)
    for (int j = n - 1; j > i && s[j] >= s.back() - third; --j) {
      const double d = (pts[j] - pts[i]).norm();
      if (d < best) best = d, best_i = i, best_j = j;
    }
  if (!(best < 0.5 * ends && best < 0.08 * (hi - lo).norm())) return pts;
  return std::vector<Point2>(pts.begin() + best_i, pts.begin() + best_j + 1);
}

Ellipse rotated_circle(const SymmetryAnnotation& symmetry, const Point2& centre, double radius) {
  Ellipse e;
  e.centre = centre;
  e.major = radius;
  e.minor = radius;
  if (symmetry.kind != SymmetryAnnotation::Kind::kExplicit) return e;
  const double n = symmetry.direction.norm();
  if (!(n > 0)) return e;
  const Point2 d = symmetry.direction / n;
  e.minor = radius * std::cos(symmetry.angle_deg * kPi / 180.0);
  e.axis_deg = std::atan2(d.x(), -d.y()) * 180.0 / kPi;  // the perpendicular (-d.y, d.x)
  return e;
}

AnnotationEditor::AnnotationEditor(int image_width, int image_height, const EditorOptions& options)
    : width_(image_width), height_(image_height), options_(options) {
  Annotations a;
  a.width = image_width;
  a.height = image_height;
  reset(a);
}

void AnnotationEditor::reset(const Annotations& annotations) {
  annotations_ = annotations;
  annotations_.width = width_;
  annotations_.height = height_;
  if (annotations_.parts.empty()) {
    PartAnnotation body;
    body.name = "body";
    annotations_.parts.push_back(body);
  }
  selected_ = 0;
  undo_.clear();
  revalidate();
}

void AnnotationEditor::set_autosave_dir(const std::filesystem::path& dir) { autosave_dir_ = dir; }

const PartAnnotation* AnnotationEditor::selected_part() const {
  if (selected_ < 0 || selected_ >= part_count()) return nullptr;
  return &annotations_.parts[static_cast<size_t>(selected_)];
}

void AnnotationEditor::revalidate() {
  ++revision_;
  AnnotationLoadOptions o;
  o.drawing_size = Eigen::Vector2i(width_, height_);
  problems_ = parse_annotations(write_annotations(annotations_), o).problems;
}

std::string AnnotationEditor::why_invalid() const {
  if (problems_.empty()) return {};
  const Problem& p = problems_.front();
  // "parts[3].outline..." -> the part's name.
  if (p.path.rfind("parts[", 0) == 0) {
    const size_t close = p.path.find(']');
    const int index = std::atoi(p.path.c_str() + 6);
    if (close != std::string::npos && index >= 0 && index < part_count()) {
      const PartAnnotation& part = annotations_.parts[static_cast<size_t>(index)];
      const std::string rest = p.path.substr(close + 1);
      if (rest.rfind(".outline", 0) == 0) return outline_problem_for_child(part.name, part.outline);
      if (rest.rfind(".midline", 0) == 0) return "Move the " + part.name + "'s middle line dots.";
      if (rest.rfind(".landmarks", 0) == 0) return "Put the " + part.name + "'s dots inside it.";
      if (rest.rfind(".attach_to", 0) == 0 || rest.empty())
        return "The " + part.name + " must touch another part.";
      return "The " + part.name + " needs fixing: " + p.message + ".";
    }
  }
  return "Something needs fixing: " + p.message + ".";
}

void AnnotationEditor::autosave() {
  autosave_error_.clear();
  if (autosave_dir_.empty()) return;
  const std::string text = write_annotations(annotations_);
  PipelineExpected<void> saved =
      write_file_atomically(autosave_dir_ / "annotations.draft.json", text);
  if (saved && valid()) saved = write_file_atomically(autosave_dir_ / "annotations.json", text);
  if (!saved) autosave_error_ = saved.error().message;
}

EditResult AnnotationEditor::commit(Annotations next, int next_selected) {
  if (write_annotations(next) == write_annotations(annotations_) && next_selected == selected_)
    return {};  // nothing changed: no undo step
  undo_.push_back({std::move(annotations_), selected_});
  annotations_ = std::move(next);
  selected_ = next_selected;
  revalidate();
  autosave();
  return {};
}

EditResult AnnotationEditor::undo() {
  if (undo_.empty()) return EditResult::refused("Nothing to undo.");
  annotations_ = std::move(undo_.back().annotations);
  selected_ = undo_.back().selected;
  undo_.pop_back();
  revalidate();
  autosave();
  return {};
}

std::string AnnotationEditor::unique_name(int index_hint) const {
  auto taken = [&](const std::string& n) {
    return std::any_of(annotations_.parts.begin(), annotations_.parts.end(),
                       [&](const PartAnnotation& p) { return p.name == n; });
  };
  if (index_hint == 0 && !taken("body")) return "body";
  if (index_hint == 1 && !taken("head")) return "head";
  for (int k = index_hint + 1;; ++k) {
    const std::string n = "part_" + std::to_string(k);
    if (!taken(n)) return n;
  }
}

EditResult AnnotationEditor::add_part() {
  if (part_count() >= 64) return EditResult::refused("That's as many parts as we can make.");
  Annotations next = annotations_;
  PartAnnotation part;
  part.name = unique_name(part_count());
  if (!next.parts.empty()) part.attach_to = next.parts[0].name;
  next.parts.push_back(part);
  return commit(std::move(next), static_cast<int>(next.parts.size()) - 1);
}

EditResult AnnotationEditor::select_part(int index) {
  if (index < 0 || index >= part_count()) return EditResult::refused("There is no such part.");
  if (index != selected_) ++revision_;
  selected_ = index;
  return {};
}

EditResult AnnotationEditor::make_twin() {
  const PartAnnotation* src = selected_part();
  if (!src) return EditResult::refused("Pick a part first.");
  if (selected_ == 0) return EditResult::refused("The body has no twin. Pick a leg or an ear.");
  if (src->mirror_of) return EditResult::refused("This part is already a twin.");
  if (src->outline.size() < 3) return EditResult::refused("Trace the part before making its twin.");
  if (part_count() >= 64) return EditResult::refused("That's as many parts as we can make.");
  Annotations next = annotations_;
  PartAnnotation twin = *src;
  twin.name = unique_name(part_count());
  twin.mirror_of = src->name;
  twin.attach_to = src->attach_to;  // both twins join the same parent
  twin.parent = twin.twin = -1;
  next.parts.push_back(twin);
  return commit(std::move(next), static_cast<int>(next.parts.size()) - 1);
}

EditResult AnnotationEditor::set_outline_from_stroke(const std::vector<Point2>& stroke) {
  if (!selected_part()) return EditResult::refused("Pick a part first.");
  std::vector<Point2> pts = merge_close(close_stroke(stroke), options_.min_stroke_px, true);
  if (pts.size() < 3) return EditResult::refused("Trace all the way around the part.");
  int inside = 0;
  for (const Point2& p : pts)
    if (p.x() >= 0 && p.y() >= 0 && p.x() <= width_ && p.y() <= height_) ++inside;
  if (2 * inside < static_cast<int>(pts.size()))
    return EditResult::refused("Trace on your drawing, inside the picture.");
  for (Point2& p : pts)
    p = Point2(std::clamp(p.x(), 0.0, 1.0 * width_), std::clamp(p.y(), 0.0, 1.0 * height_));
  double tolerance = options_.simplify_px;
  std::vector<Point2> poly = simplify_closed(pts, tolerance);
  while (static_cast<int>(poly.size()) > options_.max_outline_points) {
    tolerance *= 2;
    poly = simplify_closed(pts, tolerance);
  }
  if (poly.size() < 3) return EditResult::refused("Trace all the way around the part.");
  const double cut = cut_loops(poly);
  for (Point2& p : poly) p = round_point(p);
  poly = merge_close(poly, 0.01, true);
  if (poly.size() < 3 || polygon::find_self_intersection(poly))
    return EditResult::refused("Your line crosses itself. Trace around the part once.");
  const double area = std::abs(polygon::signed_area(poly));
  if (cut > options_.max_overlap_loss * (area + cut))
    return EditResult::refused("Your line crosses itself. Trace around the part once.");
  return set_outline(poly);
}

EditResult AnnotationEditor::set_outline(const std::vector<Point2>& outline) {
  if (!selected_part()) return EditResult::refused("Pick a part first.");
  if (outline.size() < 3 || static_cast<int>(outline.size()) > options_.max_outline_points)
    return EditResult::refused("Trace all the way around the part.");
  for (const Point2& p : outline)
    if (!p.allFinite() || p.x() < 0 || p.y() < 0 || p.x() > width_ || p.y() > height_)
      return EditResult::refused("Trace on your drawing, inside the picture.");
  if (polygon::find_self_intersection(outline))
    return EditResult::refused("Your line crosses itself. Trace around the part once.");
  if (std::abs(polygon::signed_area(outline)) < 16.0)
    return EditResult::refused("That part is too small. Trace a bigger shape.");
  Annotations next = annotations_;
  PartAnnotation& part = next.parts[static_cast<size_t>(selected_)];
  part.outline = outline;
  std::vector<LandmarkPair> kept;
  for (const LandmarkPair& pair : part.landmarks)
    if (polygon::contains(outline, pair.first) && polygon::contains(outline, pair.second))
      kept.push_back(pair);
  part.landmarks = std::move(kept);
  part.midline.clear();
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::set_plane_from_drag(const Point2& start, const Point2& end) {
  const PartAnnotation* part = selected_part();
  if (!part) return EditResult::refused("Pick a part first.");
  if (part->outline.size() < 3) return EditResult::refused("Trace the part first.");
  if ((end - start).norm() < options_.min_drag_px)
    return EditResult::refused("Drag a line to turn the part.");
  return set_symmetry(plane_from_drag(start, end, part_radius(selected_), options_.max_angle_deg));
}

EditResult AnnotationEditor::set_symmetry(const SymmetryAnnotation& symmetry) {
  if (!selected_part()) return EditResult::refused("Pick a part first.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].symmetry = symmetry;
  return commit(std::move(next), selected_);
}

bool AnnotationEditor::inside_selected(const Point2& p) const {
  const PartAnnotation* part = selected_part();
  return part && part->outline.size() >= 3 && p.allFinite() && polygon::contains(part->outline, p);
}

EditResult AnnotationEditor::add_landmark_pair(const Point2& first, const Point2& second) {
  const PartAnnotation* part = selected_part();
  if (!part) return EditResult::refused("Pick a part first.");
  if (part->outline.size() < 3) return EditResult::refused("Trace the part first.");
  if (!inside_selected(first) || !inside_selected(second))
    return EditResult::refused("Tap inside the part.");
  const Point2 a = round_point(first), b = round_point(second);
  if ((a - b).norm() < options_.min_landmark_gap_px)
    return EditResult::refused("Tap a second spot, a little apart from the first.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].landmarks.push_back({a, b});
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::set_midline_from_stroke(const std::vector<Point2>& stroke) {
  const PartAnnotation* part = selected_part();
  if (!part) return EditResult::refused("Pick a part first.");
  if (part->outline.size() < 3) return EditResult::refused("Trace the part first.");
  std::vector<Point2> pts = merge_close(stroke, options_.min_stroke_px, false);
  if (pts.size() < 2) return EditResult::refused("Drag across the part to draw its middle line.");
  pts.front() = nearest_on_polygon(part->outline, pts.front(), nullptr);
  pts.back() = nearest_on_polygon(part->outline, pts.back(), nullptr);
  if ((pts.front() - pts.back()).norm() < 4 * options_.min_stroke_px)
    return EditResult::refused("Drag across the part to draw its middle line.");
  std::vector<Point2> mid = resample_open(pts, std::max(2, options_.midline_points));
  for (Point2& p : mid) p = round_point(p);
  for (size_t i = 1; i + 1 < mid.size(); ++i)
    if (!polygon::contains(part->outline, mid[i]) &&
        polygon::distance_to_boundary(part->outline, mid[i]) > 2.0)
      return EditResult::refused("Keep the middle line inside the part.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].midline = mid;
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::move_midline_point(int index, const Point2& to) {
  const PartAnnotation* part = selected_part();
  if (!part || index < 0 || index >= static_cast<int>(part->midline.size()))
    return EditResult::refused("Drag one of the middle line's dots.");
  if (!to.allFinite()) return EditResult::refused("Drag one of the middle line's dots.");
  const bool end = index == 0 || index + 1 == static_cast<int>(part->midline.size());
  Point2 p = end ? nearest_on_polygon(part->outline, to, nullptr) : to;
  p = round_point(p);
  if (!end && !polygon::contains(part->outline, p) &&
      polygon::distance_to_boundary(part->outline, p) > 2.0)
    return EditResult::refused("Keep the middle line inside the part.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].midline[static_cast<size_t>(index)] = p;
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::insert_midline_point(int after_index, const Point2& at) {
  const PartAnnotation* part = selected_part();
  if (!part || after_index < 0 || after_index + 1 >= static_cast<int>(part->midline.size()))
    return EditResult::refused("Tap on the middle line to add a dot.");
  if (static_cast<int>(part->midline.size()) >= 64)
    return EditResult::refused("The middle line has enough dots.");
  const Point2 p = round_point(at);
  if (!polygon::contains(part->outline, p)) return EditResult::refused("Tap inside the part.");
  Annotations next = annotations_;
  auto& mid = next.parts[static_cast<size_t>(selected_)].midline;
  mid.insert(mid.begin() + after_index + 1, p);
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::clear_midline() {
  if (!selected_part()) return EditResult::refused("Pick a part first.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].midline.clear();
  return commit(std::move(next), selected_);
}

double AnnotationEditor::thickness_from_slider(double value) const {
  const double v = std::isfinite(value) ? std::clamp(value, 0.0, 1.0) : 0.5;
  const double k =
      options_.min_thickness * std::pow(options_.max_thickness / options_.min_thickness, v);
  return round_to(k, 0.01);
}

double AnnotationEditor::slider_from_thickness(double thickness) const {
  if (!(thickness > 0)) return 0.5;
  const double v = std::log(thickness / options_.min_thickness) /
                   std::log(options_.max_thickness / options_.min_thickness);
  return std::clamp(v, 0.0, 1.0);
}

double AnnotationEditor::slider_value() const {
  const PartAnnotation* part = selected_part();
  return part ? slider_from_thickness(part->thickness) : 0.5;
}

EditResult AnnotationEditor::set_thickness_from_slider(double value) {
  return set_thickness(thickness_from_slider(value));
}

EditResult AnnotationEditor::set_thickness(double thickness) {
  if (!selected_part()) return EditResult::refused("Pick a part first.");
  if (!std::isfinite(thickness)) return EditResult::refused("Slide to make it fatter or thinner.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].thickness = std::clamp(thickness, 0.05, 20.0);
  return commit(std::move(next), selected_);
}

EditResult AnnotationEditor::step_depth(int steps) {
  const PartAnnotation* part = selected_part();
  if (!part) return EditResult::refused("Pick a part first.");
  const double d = std::clamp(part->depth_offset + steps * options_.depth_step_px,
                              -options_.max_depth_px, options_.max_depth_px);
  if (d == part->depth_offset) return EditResult::refused("That's as far as it goes.");
  Annotations next = annotations_;
  next.parts[static_cast<size_t>(selected_)].depth_offset = round_to(d, 0.01);
  return commit(std::move(next), selected_);
}

double AnnotationEditor::part_radius(int index) const {
  if (index < 0 || index >= part_count()) return 0;
  const auto& outline = annotations_.parts[static_cast<size_t>(index)].outline;
  if (outline.size() < 3) return 0;
  return std::sqrt(std::abs(polygon::signed_area(outline)) / kPi);
}

Point2 rotation_centre(const Annotations& ann, int index) {
  if (index < 0 || index >= static_cast<int>(ann.parts.size())) return Point2::Zero();
  const PartAnnotation& part = ann.parts[static_cast<size_t>(index)];
  if (part.outline.size() < 3) return Point2::Zero();
  // The parent, as the loader resolves it: attach_to, the twin's parent, or the most overlap.
  auto by_name = [&](const std::string& n) {
    for (int i = 0; i < index; ++i)
      if (ann.parts[static_cast<size_t>(i)].name == n) return i;
    return -1;
  };
  int parent = -1;
  if (index > 0) {
    if (part.attach_to) {
      parent = by_name(*part.attach_to);
    } else if (part.mirror_of) {
      const int twin = by_name(*part.mirror_of);
      const auto& t = twin >= 0 ? ann.parts[static_cast<size_t>(twin)] : part;
      parent = t.attach_to ? by_name(*t.attach_to) : -1;
    }
    if (parent < 0) {
      double best = 0;
      for (int i = 0; i < index; ++i) {
        const auto& o = ann.parts[static_cast<size_t>(i)].outline;
        if (o.size() < 3) continue;
        const double a = polygon::overlap_area(part.outline, o);
        if (a > best) best = a, parent = i;
      }
    }
  }
  if (parent >= 0) {
    const auto& po = ann.parts[static_cast<size_t>(parent)].outline;
    if (po.size() >= 3)
      if (auto c = polygon::overlap_centroid(part.outline, po)) return *c;
  }
  return polygon::centroid(part.outline);
}

Point2 AnnotationEditor::plane_centre(int index) const {
  return rotation_centre(annotations_, index);
}

Point2 AnnotationEditor::nearest_on_outline(int index, const Point2& p, double* distance) const {
  if (index < 0 || index >= part_count()) {
    if (distance) *distance = std::numeric_limits<double>::infinity();
    return p;
  }
  const auto& outline = annotations_.parts[static_cast<size_t>(index)].outline;
  if (outline.empty()) {
    if (distance) *distance = std::numeric_limits<double>::infinity();
    return p;
  }
  return nearest_on_polygon(outline, p, distance);
}

}  // namespace cs::ui
