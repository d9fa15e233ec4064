// The staff/child preview of a filament print: the toy in its full texture colours next to
// the same view in the quantised filament colours (as painted for the slicer, border splits
// included), with the filament swatches underneath. A small CPU z-buffer rasteriser
// (orthographic, Lambert shading), because the GPU mesh renderer (pipeline/export/
// mesh_renderer.h, branch `render`) is not there yet; it draws the same faces the slicer gets.
//
// In:  mesh in the drawing frame (Y up, Z toward the viewer), its painting, the filaments.
// Out: CV_8UC3 BGR image, 2 * panel_px wide.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "pipeline/core/textured_mesh.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_painting.h"

namespace cs {

struct FilamentPreviewOptions {
  int panel_px = 480;
  double yaw_deg = 30;    // turn about the drawing's up axis, so the sides show
  double pitch_deg = 15;  // look slightly down on it
};

cv::Mat render_filament_preview(const TexturedMesh& mesh, const MmuPainting& painting,
                                const std::vector<Filament>& filaments,
                                const FilamentPreviewOptions& options = {});

}  // namespace cs
