// Annotation file, version 1: the checks of each part on its own (outline, symmetry, landmarks,
// midline, values) and of the relations between parts (names, attach_to, mirror_of, default
// parents by overlap). Part of the validator of annotations.cpp.
#include "pipeline/io/internal/annotations.h"

#include "pipeline/core/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs::annotations_detail {

// ---- one part, on its own ----

void Validator::check_part(const json& j, const std::string& path, PartState& s) {
  if (!j.is_object()) {
    type_problem(path, "an object", j);
    return;
  }
  s.is_object = true;
  PartAnnotation& part = s.part;
  check_keys(j, path,
             {"name", "outline", "symmetry", "landmarks", "midline", "thickness", "depth_offset",
              "attach_to", "mirror_of"});

  if (const json* name = find_key(j, "name")) {
    if (const std::string* n = string(*name, child(path, "name"))) {
      if (valid_name(*n)) {
        part.name = *n;
        s.name_ok = true;
      } else {
        add(child(path, "name"), quote(*n) + " is not a valid name (1 to 32 of A-Z a-z 0-9 _ -)");
      }
    }
  } else {
    add(child(path, "name"), "missing");
  }

  check_outline(j, path, s);

  // symmetry needs to know about landmarks; both are checked after the outline.
  const json* landmarks = find_key(j, "landmarks");
  if (landmarks) check_landmarks(*landmarks, child(path, "landmarks"), s);

  if (const json* symmetry = find_key(j, "symmetry")) {
    const std::string spath = child(path, "symmetry");
    if (symmetry->is_string() && symmetry->get_ref<const std::string&>() == "auto") {
      part.symmetry.kind = SymmetryAnnotation::Kind::kAuto;
      if (!landmarks || (landmarks->is_array() && landmarks->empty()))
        add(spath, "\"auto\" needs at least one landmark pair");
    } else if (symmetry->is_object()) {
      check_symmetry(*symmetry, spath, part.symmetry);
    } else {
      add(spath, "must be {\"direction\": [du, dv], \"angle_deg\": a} or \"auto\", not " +
                     (symmetry->is_string() ? quote(symmetry->get<std::string>())
                                            : std::string(symmetry->type_name())));
    }
  }

  if (const json* midline = find_key(j, "midline"))
    check_midline(*midline, child(path, "midline"), s);

  if (const json* thickness = find_key(j, "thickness")) {
    if (auto v = number_in(*thickness, child(path, "thickness"), kMinThickness, kMaxThickness))
      part.thickness = *v;
  }
  if (const json* depth = find_key(j, "depth_offset")) {
    // At most the image's larger side (contract); unbounded until the image size is known.
    const int side = std::max(image_width_, image_height_);
    const double bound = side > 0 ? side : std::numeric_limits<double>::max();
    if (auto v = number_in(*depth, child(path, "depth_offset"), -bound, bound))
      part.depth_offset = *v;
  }
  if (const json* attach = find_key(j, "attach_to")) {
    s.attach_given = true;
    if (const std::string* v = string(*attach, child(path, "attach_to"))) part.attach_to = *v;
  }
  if (const json* mirror = find_key(j, "mirror_of")) {
    s.mirror_given = true;
    if (const std::string* v = string(*mirror, child(path, "mirror_of"))) part.mirror_of = *v;
  }
}

void Validator::check_outline(const json& j, const std::string& path, PartState& s) {
  const std::string opath = child(path, "outline");
  const json* outline = find_key(j, "outline");
  if (!outline) {
    add(opath, "missing");
    return;
  }
  auto pts = points(*outline, opath);
  if (!pts) return;
  if (pts->size() < kMinOutlinePoints || pts->size() > kMaxOutlinePoints) {
    add(opath, "has " + std::to_string(pts->size()) + " points; an outline needs 3 to 4096");
    return;
  }
  s.part.outline = std::move(*pts);
  const auto& outline_pts = s.part.outline;
  if (image_known_) check_inside_image(outline_pts, opath);
  // Far outside any image the geometric predicates would overflow and report nonsense; such
  // points are an error already (or the image size is, and with it the whole file).
  const bool measurable = std::all_of(outline_pts.begin(), outline_pts.end(), [](const Point2& p) {
    return std::abs(p.x()) <= kMaxMeasurable && std::abs(p.y()) <= kMaxMeasurable;
  });
  if (!measurable) return;
  if (const auto hit = polygon::find_self_intersection(outline_pts)) {
    add(opath, "polygon intersects itself between points " + std::to_string(hit->first) + " and " +
                   std::to_string(hit->second));
    return;
  }
  const double area = std::abs(polygon::signed_area(outline_pts));
  if (area < kMinOutlineArea) {
    add(opath, "encloses " + num(area) + " px^2; at least 16 px^2 is required");
    return;
  }
  s.outline_ok = true;
}

// One problem for all points of a list outside the image, at the first of them.
void Validator::check_inside_image(const std::vector<Point2>& pts, const std::string& path) {
  std::size_t outside = 0, first = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!inside_image(pts[i])) {
      if (outside++ == 0) first = i;
    }
  }
  if (outside == 0) return;
  std::string message = "point " + point_text(pts[first]) + " lies outside the " +
                        std::to_string(image_width_) + " x " + std::to_string(image_height_) +
                        " image";
  if (outside > 1) message += " (" + std::to_string(outside) + " points do)";
  add(index(path, first), message);
}

bool Validator::inside_image(const Point2& p) const {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= image_width_ && p.y() <= image_height_;
}

void Validator::check_symmetry(const json& j, const std::string& path, SymmetryAnnotation& out) {
  check_keys(j, path, {"direction", "angle_deg"});
  bool ok = true;
  const json* direction = find_key(j, "direction");
  if (!direction) {
    add(child(path, "direction"), "missing");
    ok = false;
  } else if (auto d = point(*direction, child(path, "direction"))) {
    if (std::hypot(d->x(), d->y()) > 0) {
      out.direction = *d;
    } else {
      add(child(path, "direction"), "must not be zero");
      ok = false;
    }
  } else {
    ok = false;
  }
  const json* angle = find_key(j, "angle_deg");
  if (!angle) {
    add(child(path, "angle_deg"), "missing");
    ok = false;
  } else if (auto a = number_in(*angle, child(path, "angle_deg"), 0.0, kMaxAngleDeg)) {
    out.angle_deg = *a;
  } else {
    ok = false;
  }
  if (ok) out.kind = SymmetryAnnotation::Kind::kExplicit;
}

void Validator::check_landmarks(const json& j, const std::string& path, PartState& s) {
  if (!j.is_array()) {
    type_problem(path, "an array of point pairs [[u, v], [u, v]]", j);
    return;
  }
  if (j.size() > kMaxLandmarkPairs) {
    add(path, "has " + std::to_string(j.size()) + " pairs; this reader takes at most 4096");
    return;
  }
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string ppath = index(path, k);
    const json& pair = j[k];
    if (!pair.is_array() || pair.size() != 2) {
      if (pair.is_array()) {
        add(ppath, "must be a pair of points [[u, v], [u, v]], not an array of " +
                       std::to_string(pair.size()));
      } else {
        type_problem(ppath, "a pair of points [[u, v], [u, v]]", pair);
      }
      continue;
    }
    const auto a = point(pair[0], index(ppath, 0));
    const auto b = point(pair[1], index(ppath, 1));
    if (!a || !b) continue;
    if (*a == *b) add(ppath, "the two points of a pair must be distinct");
    if (s.outline_ok) {
      if (!polygon::contains(s.part.outline, *a))
        add(index(ppath, 0), "landmark " + point_text(*a) + " lies outside the outline");
      if (!polygon::contains(s.part.outline, *b))
        add(index(ppath, 1), "landmark " + point_text(*b) + " lies outside the outline");
    }
    s.part.landmarks.push_back({*a, *b});
  }
}

void Validator::check_midline(const json& j, const std::string& path, PartState& s) {
  auto pts = points(j, path);
  if (!pts) return;
  if (pts->size() < 2) {
    add(path, "has " + std::to_string(pts->size()) + " points; a midline needs at least 2");
    return;
  }
  if (pts->size() > kMaxMidlinePoints) {
    add(path, "has " + std::to_string(pts->size()) + " points; this reader takes at most 4096");
    return;
  }
  if (s.outline_ok) {
    const auto& outline = s.part.outline;
    for (std::size_t k = 0; k < pts->size(); ++k) {
      const Point2& p = (*pts)[k];
      if (!polygon::contains(outline, p) &&
          !(polygon::distance_to_boundary(outline, p) <= kMidlineTolerance)) {
        add(index(path, k), "point " + point_text(p) + " lies outside the outline (by " +
                                num(polygon::distance_to_boundary(outline, p)) + " px)");
      }
    }
    const std::size_t ends[2] = {0, pts->size() - 1};
    for (int e = 0; e < 2; ++e) {
      const Point2& p = (*pts)[ends[e]];
      const double d = polygon::distance_to_boundary(outline, p);
      if (!(d <= kMidlineTolerance)) {
        add(index(path, ends[e]), std::string(e == 0 ? "first" : "last") + " point " +
                                      point_text(p) + " must lie on the outline (within 2 px)" +
                                      "; it is " + num(d) + " px away");
      }
    }
  }
  s.part.midline = std::move(*pts);
}

// ---- relations between parts ----

// The index of the earlier part a reference names, or -1 (with a problem) when it names
// none, this part itself or a later part.
int Validator::resolve(const std::vector<PartState>& states, std::size_t i,
                       const std::string& field, const std::string& name) {
  const std::string path = child(index("parts", i), field);
  const int k = first_named(name);
  if (k < 0) {
    add(path, "no part is named " + quote(name));
    return -1;
  }
  if (static_cast<std::size_t>(k) == i) {
    add(path, std::string("a part cannot ") +
                  (field == "attach_to" ? "attach to itself" : "be its own twin"));
    return -1;
  }
  if (static_cast<std::size_t>(k) > i) {
    add(path, quote(name) + " is a later part (parts[" + std::to_string(k) +
                  "]); only an earlier part can be named" + cycle_note(states, i, k));
    return -1;
  }
  return k;
}

int Validator::first_named(const std::string& name) const {
  const auto it = first_index_.find(name);
  return it == first_index_.end() ? -1 : it->second;
}

// " (this closes a cycle: a -> b -> a)" when following references from part k leads back to
// part i, "" otherwise.
std::string Validator::cycle_note(const std::vector<PartState>& states, std::size_t i,
                                  std::size_t k) const {
  std::string chain = states[i].part.name + " -> " + states[k].part.name;
  std::size_t at = k;
  for (std::size_t step = 0; step < std::min(states.size(), kMaxParts); ++step) {
    const PartAnnotation& p = states[at].part;
    const std::optional<std::string>& ref = p.attach_to ? p.attach_to : p.mirror_of;
    if (!ref) return "";
    const int next = first_named(*ref);
    if (next < 0) return "";
    chain += " -> " + states[next].part.name;
    if (static_cast<std::size_t>(next) == i) return " (this closes a cycle: " + chain + ")";
    at = static_cast<std::size_t>(next);
  }
  return "";
}

void Validator::check_relations(std::vector<PartState>& states) {
  for (std::size_t i = 0; i < states.size(); ++i) {
    PartState& s = states[i];
    if (!s.name_ok) continue;
    const auto [it, fresh] = first_index_.emplace(s.part.name, static_cast<int>(i));
    if (!fresh) {
      add(child(index("parts", i), "name"), "duplicate name " + quote(s.part.name) +
                                                " (also parts[" + std::to_string(it->second) +
                                                "].name)");
    }
  }

  // parent_known[i]: parts[i].parent is settled (-1 only for the root).
  std::vector<bool> parent_known(states.size(), false);
  for (std::size_t i = 0; i < states.size(); ++i) {
    PartState& s = states[i];
    PartAnnotation& part = s.part;
    if (!s.is_object) continue;
    const std::string path = index("parts", i);

    int explicit_parent = -1;
    if (part.attach_to) explicit_parent = resolve(states, i, "attach_to", *part.attach_to);
    if (part.mirror_of) part.twin = resolve(states, i, "mirror_of", *part.mirror_of);

    if (i == 0) {
      // The root attaches to nothing; resolve() has already refused any name it gives.
      parent_known[i] = !s.attach_given && !s.mirror_given;
      continue;
    }
    if (s.mirror_given) {
      if (part.twin < 0) continue;
      const auto twin = static_cast<std::size_t>(part.twin);
      if (twin == 0) {
        add(child(path, "mirror_of"), quote(*part.mirror_of) +
                                          " is the root part, which attaches to nothing; "
                                          "twins must share a parent");
        continue;
      }
      if (!parent_known[twin]) continue;  // the twin's own problems are reported
      const int twin_parent = states[twin].part.parent;
      if (s.attach_given) {
        if (explicit_parent < 0) continue;
        if (explicit_parent != twin_parent) {
          add(child(path, "mirror_of"),
              quote(*part.mirror_of) + " attaches to " +
                  quote(states[static_cast<std::size_t>(twin_parent)].part.name) +
                  " but this part attaches to " +
                  quote(states[static_cast<std::size_t>(explicit_parent)].part.name));
          continue;
        }
      }
      part.parent = twin_parent;
      parent_known[i] = true;
    } else if (s.attach_given) {
      if (explicit_parent < 0) continue;
      part.parent = explicit_parent;
      parent_known[i] = true;
    } else {
      // Default: the earlier part overlapping this one most. Only decidable when every outline
      // involved is sound; otherwise their own problems are reported.
      if (!s.outline_ok) continue;
      bool all_sound = true;
      for (std::size_t k = 0; k < i; ++k) all_sound = all_sound && states[k].outline_ok;
      if (!all_sound) continue;
      int best = -1;
      double best_area = kMinOverlapArea;
      for (std::size_t k = 0; k < i; ++k) {
        const double area = polygon::overlap_area(part.outline, states[k].part.outline);
        if (area > best_area) {
          best_area = area;
          best = static_cast<int>(k);
        }
      }
      if (best < 0) {
        add(path,
            "overlaps no earlier part and names none in attach_to; every part must "
            "join the creature");
        continue;
      }
      part.parent = best;
      parent_known[i] = true;
    }
  }
}

}  // namespace cs::annotations_detail
