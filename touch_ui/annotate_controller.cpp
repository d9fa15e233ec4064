#include "touch_ui/annotate_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cs::ui {
namespace {

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b, Point2* nearest) {
  const Point2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Point2 q = a + t * ab;
  if (nearest) *nearest = q;
  return (p - q).norm();
}

}  // namespace

const char* to_string(Tool tool) {
  switch (tool) {
    case Tool::kOutline:
      return "outline";
    case Tool::kPlane:
      return "plane";
    case Tool::kLandmarks:
      return "landmarks";
    case Tool::kMidline:
      return "midline";
  }
  return "outline";
}

AnnotateController::AnnotateController(const ScreenConfig& screen, const cv::Mat& drawing_bgr8,
                                       int image_width, int image_height,
                                       const std::optional<Annotations>& initial,
                                       const AnnotateControllerOptions& options)
    : screen_(screen), options_(options), editor_(image_width, image_height, options.editor) {
  if (initial) editor_.reset(*initial);
  if (options_.snap_outline && !drawing_bgr8.empty() && drawing_bgr8.type() == CV_8UC3)
    snapper_ = std::make_unique<OutlineSnapper>(
        OutlineSnapper::with_suggestion(drawing_bgr8, options_.snapping));
  relayout();
  reset_live();
}

void AnnotateController::sync() const {
  if (synced_revision_ == editor_.revision()) return;
  relayout();
  reset_live();
}

void AnnotateController::relayout() const {
  PartListView parts;
  for (const PartAnnotation& p : editor_.annotations().parts) parts.names.push_back(p.name);
  parts.selected = editor_.selected();
  layout_ =
      annotate_layout(screen_, editor_.annotations().width, editor_.annotations().height, parts);
  if (snapper_) snapper_->set_band_px(mm_to_image_px(options_.snap_band_mm));
}

double AnnotateController::mm_to_image_px(double mm) const {
  const double scale = layout_.drawing && layout_.drawing->scale > 0 ? layout_.drawing->scale : 1.0;
  return mm * screen_.px_per_mm() / scale;
}
double AnnotateController::tap_slop_px() const {
  return options_.tap_slop_mm * screen_.px_per_mm();
}

void AnnotateController::reset_live() const {
  live_ = editor_.annotations();
  ++live_revision_;
  synced_revision_ = editor_.revision();
}

void AnnotateController::set_message(const EditResult& r) { message_ = r.ok ? "" : r.reason; }

void AnnotateController::set_tool(Tool tool) {
  tool_ = tool;
  pending_landmark_.reset();
  switch (tool) {
    case Tool::kOutline:
      message_ = "Trace around the part with your finger.";
      break;
    case Tool::kPlane:
      message_ = "Drag a line to turn the part.";
      break;
    case Tool::kLandmarks:
      message_ = "Tap an eye, then its partner.";
      break;
    case Tool::kMidline:
      message_ = "Drag across the part for its middle line.";
      break;
  }
}

ControllerResult AnnotateController::handle(const TouchPoint& touch) {
  ControllerResult out;
  sync();
  if (!std::isfinite(touch.x) || !std::isfinite(touch.y)) return out;
  if (finger_ >= 0 && touch.finger != finger_) return out;  // one finger at a time
  switch (touch.phase) {
    case TouchPoint::Phase::kDown: {
      if (finger_ >= 0) {  // a second down without an up: drop the unfinished gesture
        gesture_ = Gesture::kNone;
        stroke_image_.clear();
        handle_ = -1;
        reset_live();
      }
      finger_ = touch.finger;
      down_screen_ = last_screen_ = Eigen::Vector2d(touch.x, touch.y);
      travel_px_ = 0;
      const Element* e = layout_.hit(touch.x, touch.y);
      gesture_ = Gesture::kIgnored;
      if (!e) return out;
      if (e->kind == ElementKind::kButton) {
        gesture_ = Gesture::kButton;
        return press(*e);  // buttons act on press
      }
      if (e->kind == ElementKind::kSlider) {
        gesture_ = Gesture::kSlider;
        return move(touch);
      }
      if (e->kind == ElementKind::kViewport && e->id == "drawing")
        return down_in_drawing(viewport().to_image(down_screen_));
      return out;
    }
    case TouchPoint::Phase::kMove:
      if (finger_ < 0) return out;
      return move(touch);
    case TouchPoint::Phase::kUp:
      if (finger_ < 0) return out;
      return up(touch);
  }
  return out;
}

ControllerResult AnnotateController::press(const Element& e) {
  ControllerResult out;
  const int depth_before = editor_.undo_depth();
  const int selected_before = editor_.selected();
  EditResult r;
  if (e.id == "tool_outline") {
    set_tool(Tool::kOutline);
  } else if (e.id == "tool_plane") {
    set_tool(Tool::kPlane);
  } else if (e.id == "tool_landmarks") {
    set_tool(Tool::kLandmarks);
  } else if (e.id == "tool_midline") {
    set_tool(Tool::kMidline);
  } else if (e.id == "undo") {
    r = editor_.undo();
    set_message(r);
  } else if (e.id.rfind("part_", 0) == 0) {
    r = editor_.select_part(std::atoi(e.id.c_str() + 5));
    set_message(r);
  } else if (e.id == "add_part") {
    r = editor_.add_part();
    set_message(r);
    if (r) set_tool(Tool::kOutline);
  } else if (e.id == "make_twin") {
    r = editor_.make_twin();
    set_message(r);
  } else if (e.id == "depth_back" || e.id == "depth_front") {
    r = editor_.step_depth(e.id == "depth_front" ? 1 : -1);
    set_message(r);
  } else if (e.action == UiAction::kMakeIt) {
    if (editor_.valid())
      out.action = UiAction::kMakeIt;
    else
      message_ = editor_.why_invalid();
  } else if (e.action == UiAction::kRetake || e.action == UiAction::kCancel) {
    out.action = e.action;
  }
  if (editor_.selected() != selected_before) pending_landmark_.reset();
  out.annotations_changed = editor_.undo_depth() != depth_before || e.id == "undo";
  if (out.annotations_changed || editor_.selected() != selected_before) {
    relayout();
    reset_live();
    out.live_changed = true;
  }
  return out;
}

ControllerResult AnnotateController::down_in_drawing(const Eigen::Vector2d& image) {
  ControllerResult out;
  const PartAnnotation* part = editor_.selected_part();
  const bool traced = part && part->outline.size() >= 3;
  switch (tool_) {
    case Tool::kOutline:
      gesture_ = Gesture::kStroke;
      stroke_image_ = {image};
      break;
    case Tool::kPlane:
      if (!traced) {
        message_ = "Trace the part first.";
        gesture_ = Gesture::kIgnored;
      } else {
        gesture_ = Gesture::kPlaneDrag;
      }
      break;
    case Tool::kLandmarks:
      gesture_ = Gesture::kLandmark;
      break;
    case Tool::kMidline: {
      if (!traced) {
        message_ = "Trace the part first.";
        gesture_ = Gesture::kIgnored;
        break;
      }
      const double grab = mm_to_image_px(options_.handle_radius_mm);
      handle_ = -1;
      double best = grab;
      for (size_t i = 0; i < part->midline.size(); ++i) {
        const double d = (part->midline[i] - image).norm();
        if (d <= best) best = d, handle_ = static_cast<int>(i);
      }
      gesture_ = handle_ >= 0 ? Gesture::kHandle : Gesture::kStroke;
      stroke_image_ = {image};
      break;
    }
  }
  return out;
}

ControllerResult AnnotateController::move(const TouchPoint& touch) {
  ControllerResult out;
  last_screen_ = Eigen::Vector2d(touch.x, touch.y);
  travel_px_ = std::max(travel_px_, (last_screen_ - down_screen_).norm());
  if (!layout_.drawing) return out;
  const Point2 image = viewport().to_image(last_screen_);
  switch (gesture_) {
    case Gesture::kSlider: {
      const Element* s = layout_.find("thickness");
      if (!s || s->rect.w <= 0) return out;
      slider_live_ = std::clamp((touch.x - s->rect.x) / s->rect.w, 0.0, 1.0);
      if (PartAnnotation* p =
              editor_.selected() >= 0 && editor_.selected() < static_cast<int>(live_.parts.size())
                  ? &live_.parts[static_cast<size_t>(editor_.selected())]
                  : nullptr) {
        p->thickness = editor_.thickness_from_slider(slider_live_);
        ++live_revision_;
        out.live_changed = true;
      }
      return out;
    }
    case Gesture::kStroke:
      if (stroke_image_.size() < 100000) stroke_image_.push_back(image);
      return out;
    case Gesture::kPlaneDrag: {
      const Point2 start = viewport().to_image(down_screen_);
      const int i = editor_.selected();
      if ((image - start).norm() < editor_.options().min_drag_px) return out;
      live_.parts[static_cast<size_t>(i)].symmetry =
          plane_from_drag(start, image, editor_.part_radius(i), editor_.options().max_angle_deg);
      ++live_revision_;
      out.live_changed = true;
      return out;
    }
    case Gesture::kHandle: {
      const int i = editor_.selected();
      auto& mid = live_.parts[static_cast<size_t>(i)].midline;
      if (handle_ < 0 || handle_ >= static_cast<int>(mid.size())) return out;
      const bool end = handle_ == 0 || handle_ + 1 == static_cast<int>(mid.size());
      mid[static_cast<size_t>(handle_)] = end ? editor_.nearest_on_outline(i, image) : image;
      ++live_revision_;
      out.live_changed = true;
      return out;
    }
    default:
      return out;
  }
}

ControllerResult AnnotateController::up(const TouchPoint& touch) {
  (void)touch;  // lifts where the last down or move was
  ControllerResult out;
  const Gesture gesture = gesture_;
  gesture_ = Gesture::kNone;
  finger_ = -1;
  if (!layout_.drawing) return out;
  const int depth_before = editor_.undo_depth();
  const Point2 image = viewport().to_image(last_screen_);
  const bool tap = travel_px_ <= tap_slop_px();
  EditResult r;
  switch (gesture) {
    case Gesture::kSlider:
      r = editor_.set_thickness_from_slider(slider_live_);
      set_message(r);
      break;
    case Gesture::kStroke:
      if (stroke_image_.empty() || stroke_image_.back() != image) stroke_image_.push_back(image);
      if (tool_ == Tool::kOutline) {
        if (tap) {
          message_ = "Trace all the way around the part.";
        } else {
          const std::vector<Point2> closed = close_stroke(stroke_image_);
          r = editor_.set_outline_from_stroke(snapper_ ? snapper_->snap(closed) : closed);
          set_message(r);
        }
      } else if (tool_ == Tool::kMidline) {
        const PartAnnotation* part = editor_.selected_part();
        if (tap && part && part->midline.size() >= 2) {
          // A tap on the line adds a dot there.
          int seg = -1;
          double best = mm_to_image_px(options_.handle_radius_mm);
          for (size_t k = 0; k + 1 < part->midline.size(); ++k) {
            const double d =
                distance_to_segment(image, part->midline[k], part->midline[k + 1], nullptr);
            if (d <= best) best = d, seg = static_cast<int>(k);
          }
          if (seg >= 0)
            r = editor_.insert_midline_point(seg, image);
          else
            r = EditResult::refused("Drag a dot to bend the middle line.");
          set_message(r);
        } else if (tap) {
          message_ = "Drag across the part for its middle line.";
        } else {
          r = editor_.set_midline_from_stroke(stroke_image_);
          set_message(r);
        }
      }
      break;
    case Gesture::kPlaneDrag:
      r = editor_.set_plane_from_drag(viewport().to_image(down_screen_), image);
      set_message(r);
      break;
    case Gesture::kLandmark:
      if (!pending_landmark_) {
        if (editor_.inside_selected(image)) {
          pending_landmark_ = image;
          message_ = "Now tap its partner.";
        } else {
          message_ = editor_.selected_part() && editor_.selected_part()->outline.size() >= 3
                         ? "Tap inside the part."
                         : "Trace the part first.";
        }
      } else {
        r = editor_.add_landmark_pair(*pending_landmark_, image);
        set_message(r);
        if (r) pending_landmark_.reset();
      }
      break;
    case Gesture::kHandle:
      r = editor_.move_midline_point(handle_, image);
      set_message(r);
      break;
    default:
      break;
  }
  stroke_image_.clear();
  handle_ = -1;
  out.annotations_changed = editor_.undo_depth() != depth_before;
  if (out.annotations_changed) relayout();
  reset_live();
  out.live_changed = true;
  return out;
}

AnnotateView AnnotateController::view() const {
  sync();
  AnnotateView v;
  v.tool = tool_;
  v.selected_part = editor_.selected();
  v.valid = editor_.valid();
  v.message = message_;
  if (!layout_.drawing) return v;
  const DrawingViewport& vp = *layout_.drawing;
  for (const PartAnnotation& part : live_.parts) {
    v.outlines.emplace_back();
    for (const Point2& p : part.outline) v.outlines.back().push_back(vp.to_screen(p));
    v.landmarks.emplace_back();
    for (const LandmarkPair& pair : part.landmarks)
      v.landmarks.back().emplace_back(vp.to_screen(pair.first), vp.to_screen(pair.second));
  }
  for (const Point2& p : stroke_image_) v.stroke.push_back(vp.to_screen(p));
  if (gesture_ != Gesture::kStroke) v.stroke.clear();
  const int i = editor_.selected();
  const bool has_part = i >= 0 && i < static_cast<int>(live_.parts.size());
  if (gesture_ == Gesture::kPlaneDrag) v.drag_line = std::make_pair(down_screen_, last_screen_);
  if (tool_ == Tool::kPlane && has_part && editor_.part_radius(i) > 0) {
    Ellipse e = rotated_circle(live_.parts[static_cast<size_t>(i)].symmetry,
                               editor_.plane_centre(i), editor_.part_radius(i));
    e.centre = vp.to_screen(e.centre);
    e.major *= vp.scale;
    e.minor *= vp.scale;
    v.rotated_circle = e;
  }
  if (pending_landmark_) v.pending_landmark = vp.to_screen(*pending_landmark_);
  if (gesture_ == Gesture::kLandmark) v.landmark_finger = last_screen_;
  if (has_part)
    for (const Point2& p : live_.parts[static_cast<size_t>(i)].midline)
      v.midline_handles.push_back(vp.to_screen(p));
  v.active_handle = gesture_ == Gesture::kHandle ? handle_ : -1;
  v.slider_value = gesture_ == Gesture::kSlider ? slider_live_ : editor_.slider_value();
  return v;
}

}  // namespace cs::ui
