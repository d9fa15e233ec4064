// Paper 5.2 (texture transfer), after Ling and Jacobs 2007: inner-distance shape context (IDSC)
// descriptors on closed 2D outlines and their correspondence by dynamic programming over the
// cyclic order, pinned at the junction so that no limb comes out upside down.
//
// Frame: any planar frame with y up (the pipeline uses the drawing frame, pixels). Outlines are
// simple closed polylines, first point not repeated, either orientation; they are resampled
// counter-clockwise from a start point, so sample 0 is the point nearest the given junction.
#pragma once

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace cs {

// N points at uniform arc-length spacing along a closed polyline, counter-clockwise, sample 0 the
// polyline point nearest `start` (projected onto the polyline). arc[i] is sample i's arc length
// from sample 0 as a fraction of the perimeter, in [0, 1).
struct OutlineSamples {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> arc;
  double perimeter = 0;
  double start_arc = 0;   // arc length of sample 0 from the first point of the ccw polyline
  bool reversed = false;  // the input was clockwise (and was reversed)
};
OutlineSamples sample_closed_outline(const std::vector<Eigen::Vector2d>& outline,
                                     const Eigen::Vector2d& start, int num_samples);

// Inner distances between the vertices of a simple polygon: shortest paths inside it, through a
// visibility graph on its vertices (an edge where the segment stays inside or on the boundary)
// and Floyd-Warshall. next(i, j) is the first vertex after i on the path to j (-1: unreachable).
struct InnerDistances {
  Eigen::MatrixXd distance;  // N x N, same unit as the input
  Eigen::MatrixXi next;      // N x N
};
InnerDistances inner_distances(const std::vector<Eigen::Vector2d>& polygon);

struct ShapeContextOptions {
  int distance_bins = 5;          // log-spaced, of the inner distance over the mean inner distance
  int angle_bins = 12;            // inner angle, against the outline's tangent
  double min_log_radius = 0.125;  // bin edges (relative to the mean inner distance)
  double max_log_radius = 2.0;
};

// One normalised histogram (distance_bins * angle_bins, sums to 1) per polygon vertex: over the
// other vertices, the log inner distance and the inner angle (the angle from the tangent at the
// vertex to the first segment of the shortest inner path). Invariant to translation, rotation
// and uniform scale. Votes are split bilinearly between neighbouring bins (angles cyclically), so
// the descriptor changes continuously with the shape. Rows: vertices.
Eigen::MatrixXd inner_distance_shape_contexts(const std::vector<Eigen::Vector2d>& polygon,
                                              const InnerDistances& distances,
                                              const ShapeContextOptions& options = {});

// Chi-square cost between every pair of descriptors: rows of a against rows of b, in [0, 1].
Eigen::MatrixXd chi_square_costs(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

struct CyclicMatchOptions {
  // Added to a step that advances one outline only (a point matched to several): keeps the path
  // near the diagonal where descriptors are ambiguous.
  double stretch_penalty = 0.05;
};

// Monotone correspondence of two cyclic sequences by dynamic programming (dynamic time warping
// over the cyclic order) on a cost matrix (rows: sequence a, columns: b). `anchors` are pairs
// that must be matched, in increasing order in both sequences; the first must be (0, 0) (the
// junction). Every index of both sequences appears in at least one pair; pairs come in order,
// both indices non-decreasing, and the cycle closes back to the first anchor. Empty with `error`
// set when the anchors are not monotone.
struct CyclicMatch {
  std::vector<std::pair<int, int>> pairs;
  double cost = 0;
  std::string error;
  bool ok() const { return error.empty(); }
};
CyclicMatch match_cyclic_sequences(const Eigen::MatrixXd& cost,
                                   const std::vector<std::pair<int, int>>& anchors,
                                   const CyclicMatchOptions& options = {});

}  // namespace cs
