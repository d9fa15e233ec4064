// The annotate screen's editing model (issue #5) over cs::Annotations for a drawing of known
// size: parts, the paper's four tools (section 4.1: outline, symmetry plane by drag line,
// landmark pairs, midline), thickness, depth offset, "make a twin" (mirror_of) and undo.
//
// In: image-pixel geometry (u right, v down) from the controller. Out: the annotations, whether
// they are a valid annotation file (parse_annotations of write_annotations, for this drawing's
// size) and why not, and autosaved files. Every committed change is one undo step and undo
// restores exactly the previous annotation file. A refused edit changes nothing and says why
// in one short sentence for the child.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/io/annotations.h"

namespace cs::ui {

struct EditorOptions {
  double simplify_px = 0.75;      // Douglas-Peucker tolerance for a traced outline
  double min_stroke_px = 2.0;     // stroke points closer than this are merged
  double max_overlap_loss = 0.2;  // a self-crossing trace is repaired by cutting the loops it
                                  // makes; refused when they hold more than this of its area
  int max_outline_points = 4096;
  double min_landmark_gap_px = 3.0;
  int midline_points = 5;  // control points of a midline made from a stroke
  double min_thickness = 0.25, max_thickness = 4.0;  // the slider's ends (log scale)
  double depth_step_px = 10.0;                       // one press of depth + or -
  double max_depth_px = 400.0;
  double min_drag_px = 4.0;  // a plane drag line shorter than this changes nothing
  double max_angle_deg = 85.0;
};

struct EditResult {
  bool ok = true;
  std::string reason;  // for the child when !ok ("Your line crosses itself ...")
  explicit operator bool() const { return ok; }
  static EditResult refused(std::string why) { return {false, std::move(why)}; }
};

// The paper's drag line: from its start to its end (image px) on a part whose rotated-circle
// radius is `radius` (image px). Direction of P(n) = end - start; the line is the projection of
// the plane normal of length `radius`, so sin(angle) = |end - start| / radius (clamped to
// max_angle_deg). Rounded to what the file keeps (direction 4 decimals, angle 0.1 degree).
SymmetryAnnotation plane_from_drag(const Point2& start, const Point2& end, double radius,
                                   double max_angle_deg = 85.0);

// A finger trace of a closed outline, its ends trimmed where it overshoots its start (or began
// before the loop): the stroke is cut at the closest pass of its last third by its first third,
// when that pass is much closer than the two ends are to each other. Image px.
std::vector<Point2> close_stroke(const std::vector<Point2>& stroke);

// The rotated circle of a plane: a circle of `radius` in the symmetry plane about `centre`,
// projected into the drawing: an ellipse with semi-axis `radius` across the direction and
// radius * cos(angle) along it. image px; `axis_deg` is the direction of the long axis.
struct Ellipse {
  Point2 centre = Point2::Zero();
  double major = 0, minor = 0;  // semi-axes
  double axis_deg = 0;          // angle of the major axis from +u towards +v
};
Ellipse rotated_circle(const SymmetryAnnotation& symmetry, const Point2& centre, double radius);

// The centre the part's plane rotates about (annotations.md): the outline's centroid for the
// root (or a part that overlaps no earlier part), else the centre of its overlap with its
// parent (attach_to, the twin's parent, or the earlier part it overlaps most). image px.
Point2 rotation_centre(const Annotations& annotations, int index);

class AnnotationEditor {
 public:
  AnnotationEditor(int image_width, int image_height, const EditorOptions& options = {});

  // Replaces everything (resume from a file or start from suggestions); clears undo. The
  // first part is selected. Does not autosave.
  void reset(const Annotations& annotations);
  // From now on every committed change writes `dir`/annotations.draft.json (always) and
  // `dir`/annotations.json (when valid), each atomically. Empty path: no autosave.
  void set_autosave_dir(const std::filesystem::path& dir);
  const std::string& autosave_error() const { return autosave_error_; }

  const Annotations& annotations() const { return annotations_; }
  std::string file_text() const { return write_annotations(annotations_); }
  int part_count() const { return static_cast<int>(annotations_.parts.size()); }
  int selected() const { return selected_; }  // -1 when there are no parts
  // Grows with every change of the annotations or the selection (for views to resync).
  uint64_t revision() const { return revision_; }
  const PartAnnotation* selected_part() const;
  const EditorOptions& options() const { return options_; }

  // Validity of the current state as an annotation file for this drawing.
  bool valid() const { return problems_.empty(); }
  const std::vector<Problem>& problems() const { return problems_; }
  std::string why_invalid() const;  // one sentence for the child, "" when valid

  // Parts. add_part names it body, head, part_3, ... (unique), attaches it to the root and
  // selects it; its outline is empty until traced.
  EditResult add_part();
  EditResult select_part(int index);  // not an undo step
  // A new part mirror_of the selected one (its far-side twin), with a copy of its outline,
  // symmetry, landmarks, midline, thickness and depth, attached to the same parent.
  EditResult make_twin();

  // Tools (all in image px).
  // Outline of the selected part from a finger stroke (already snapped if wanted): merged,
  // closed, simplified, made simple by cutting small loops. Drops landmarks that leave the
  // outline and the midline (its ends must lie on the outline).
  EditResult set_outline_from_stroke(const std::vector<Point2>& stroke);
  EditResult set_outline(const std::vector<Point2>& outline);  // exact, validated
  // Symmetry plane from the paper's drag line (plane_from_drag with the part's radius).
  EditResult set_plane_from_drag(const Point2& start, const Point2& end);
  EditResult set_symmetry(const SymmetryAnnotation& symmetry);
  // Landmark pair, in the order tapped. Both inside the selected outline and distinct.
  EditResult add_landmark_pair(const Point2& first, const Point2& second);
  bool inside_selected(const Point2& p) const;
  // Midline: from a stroke (ends moved onto the outline, resampled to midline_points), a
  // control point moved (ends stay on the outline), a point inserted after `index`, cleared.
  EditResult set_midline_from_stroke(const std::vector<Point2>& stroke);
  EditResult move_midline_point(int index, const Point2& to);
  EditResult insert_midline_point(int after_index, const Point2& at);
  EditResult clear_midline();
  // Thickness k from the slider (0..1, log scale between min and max thickness).
  EditResult set_thickness_from_slider(double value);
  EditResult set_thickness(double thickness);
  double slider_value() const;  // of the selected part
  double thickness_from_slider(double value) const;
  double slider_from_thickness(double thickness) const;
  // Depth offset of the selected part: +1 or -1 steps of depth_step_px.
  EditResult step_depth(int steps);

  // Undo: every committed change above is one step.
  bool can_undo() const { return !undo_.empty(); }
  EditResult undo();
  int undo_depth() const { return static_cast<int>(undo_.size()); }

  // Geometry the controller needs.
  double part_radius(int index) const;   // sqrt(area / pi) of its outline, image px
  Point2 plane_centre(int index) const;  // rotation centre (centroid, or junction centre)
  Point2 nearest_on_outline(int index, const Point2& p, double* distance = nullptr) const;

 private:
  struct Snapshot {
    Annotations annotations;
    int selected = -1;
  };
  EditResult commit(Annotations next, int next_selected);
  void revalidate();
  void autosave();
  std::string unique_name(int index_hint) const;

  int width_, height_;
  EditorOptions options_;
  Annotations annotations_;
  int selected_ = -1;
  uint64_t revision_ = 0;
  std::vector<Snapshot> undo_;
  std::vector<Problem> problems_;
  std::filesystem::path autosave_dir_;
  std::string autosave_error_;
};

}  // namespace cs::ui
