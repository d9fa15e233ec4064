// preview.png: the textured creature from the drawing's view and from novel views, side by side
// on a light background, each view labelled underneath, with a soft contact shadow.
// In: a TexturedMesh (drawing frame, pixels) and a MeshRenderer. Out: a CV_8UC3 BGR image,
// views x panel_size wide (plus gutters) and panel_size plus the label band high.
#pragma once

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"
#include "pipeline/export/mesh_renderer.h"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace cs {

struct PreviewView {
  std::string label;
  OrbitViewOptions orbit;  // yaw 0, pitch 0 is the drawing's own view direction
  MeshShading shading = MeshShading::kHeadlight;
  double ambient = 0.55;
};

// The default views: the drawing's own view, then three-quarter views from the left and right.
std::vector<PreviewView> default_preview_views();

struct PreviewOptions {
  std::vector<PreviewView> views = default_preview_views();
  int panel_size = 512;  // each view is rendered into panel_size x panel_size pixels
  int gutter = 16;       // space between and around the panels
  bool labels = true;
  cv::Scalar background{246, 244, 242};  // BGR, a light warm grey
  cv::Scalar label_colour{90, 84, 80};
  // A TrueType font for the labels; when it cannot be loaded, OpenCV's Hershey font is used.
  std::string font_file = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  bool contact_shadow = true;
};

// Renders the views (one renderer call, so the mesh is uploaded once) and lays them out: a
// CV_8UC3 BGR image, or kInvalidInput (options, mesh) or the renderer's error, "preview: ...".
PipelineExpected<cv::Mat> compose_preview(MeshRenderer& renderer, const TexturedMesh& mesh,
                                          const PreviewOptions& options = {});

// Encodes `image` as PNG and writes it atomically (pipeline/io/atomic_file.h). Errors:
// kInvalidInput (an empty image), kFormat (PNG encoding failed), kIo (the file was not written).
PipelineExpected<void> write_preview_png(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace cs
