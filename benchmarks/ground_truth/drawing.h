// The ground-truth benchmark's views of a truth model (issue #12): the orthographic drawing a
// child might make of it (each part its own colour, contour lines where parts or the silhouette
// meet), and the annotations a person would make on that drawing, derived by code from the 3D
// parts (outlines from the projected part silhouettes, the hidden portions included; landmark
// pairs from model features; midlines from the near half of each symmetry curve; planes).
//
// Frames: model frame (truth_model.h) -> drawing frame (X = u, Y = H - v, Z toward the viewer,
// pixels) by fit_view; images in image coordinates (u right, v down).
#pragma once

#include "benchmarks/ground_truth/truth_model.h"
#include "pipeline/io/annotations.h"

#include <opencv2/core.hpp>

#include <vector>

namespace cs::ground_truth {

// Yaw 0 is a pure side view of the +x side; yaw turns the head toward the viewer, pitch shows
// the back from above.
struct ViewSpec {
  double yaw_deg = 30, pitch_deg = 15;
  int width = 800, height = 600;
  double margin = 0.12;  // share of each side left free
};

struct ModelView {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // model -> drawing directions
  double scale = 1;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  int width = 0, height = 0;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  TriMesh apply(const TriMesh& m) const;
  Plane apply(const Plane& p) const;  // unit normal with n.z >= 0
};

ModelView fit_view(const TruthModel& model, const ViewSpec& view);

// A camera turned by yaw and pitch about the model's centre, for novel views of two meshes that
// are already in the same (drawing) frame.
Eigen::Matrix3d view_rotation(double yaw_deg, double pitch_deg);

// Part labels (index into `meshes`, -1 for paper) and depths of the nearest surface, image
// coordinates; meshes in the drawing frame.
cv::Mat1i label_image(const std::vector<TriMesh>& meshes, int width, int height);
// Silhouette of one mesh, image coordinates.
cv::Mat1b silhouette(const TriMesh& mesh_in_drawing_frame, int width, int height);

// The drawing: paper, each part filled with its own colour, 2 px contours. CV_8UC3 BGR.
cv::Mat3b drawing(const cv::Mat1i& labels);

enum class Workflow { kGivenPlanes, kInherit };
const char* to_string(Workflow w);

// The annotations of the model in this view. Given planes: the body first, every part with its
// true plane. Inherit (paper section 6): the head first with "auto" from its landmark pairs,
// every other part inheriting. truth_part[i] is the truth part of annotated part i.
Annotations annotate(const TruthModel& model, const ModelView& view, Workflow workflow,
                     std::vector<int>& truth_part);

}  // namespace cs::ground_truth
