// The staff/child preview of a filament print: the toy in its full texture colours next to
// the same view in the quantised filament colours (as painted for the slicer, border splits
// included), with the filament swatches underneath. Both panels are drawn by a MeshRenderer
// (pipeline/export/mesh_renderer.h; render/ registers "egl"), from one camera, so they line
// up pixel for pixel. The filament panel renders filament_coloured_mesh(): every painted part
// of every face as its own triangle, textured from a palette of flat filament colours, so the
// renderer interface needs nothing beyond a TexturedMesh.
//
// In:  mesh in the drawing frame (Y up, Z toward the viewer), its painting, the filaments.
// Out: CV_8UC3 BGR image, 2 * panel_px wide and 30 + panel_px + 40 high (labels, the two
//      panels, swatches); or an error.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/textured_mesh.h"
#include "pipeline/export/mesh_renderer.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_painting.h"

namespace cs {

// The painted parts as triangles (same frame as `mesh`; corners shared where they are the
// same combination of the same mesh vertices, so shading stays as smooth as the input's), uv
// into a palette texture of one flat block per filament. face_filament: #F of the result,
// the filament index of each triangle. Faces whose code does not decode are left out and
// counted in `undecodable`.
struct FilamentColouredMesh {
  TexturedMesh mesh;
  std::vector<int> face_filament;
  int undecodable = 0;
};
FilamentColouredMesh filament_coloured_mesh(const TexturedMesh& mesh, const MmuPainting& painting,
                                            const std::vector<Filament>& filaments);

struct FilamentPreviewOptions {
  int panel_px = 480;
  double yaw_deg = 30;    // turn about the drawing's up axis, so the sides show
  double pitch_deg = 15;  // look slightly down on it
  double ambient = 0.55;  // headlight shading, as preview.png
  cv::Scalar background{245, 245, 245};
};

struct FilamentPreviewImage {
  cv::Mat image;      // CV_8UC3 BGR
  MeshCamera camera;  // the camera of both panels (the right panel is offset by panel_px)
  int panel_top = 0;  // image row of the panels' row 0
};

// A background for the panels that no filament melts into: of a few soft colours (pale sky
// blue, warm sand, mid grey, pale mint) the one farthest (CIE76) from every filament. BGR.
cv::Scalar filament_preview_background(const std::vector<Filament>& filaments);

// Errors, "filament preview: ...": kInvalidInput (options, mesh, painting, filaments) or the
// renderer's.
PipelineExpected<FilamentPreviewImage> render_filament_preview(
    MeshRenderer& renderer, const TexturedMesh& mesh, const MmuPainting& painting,
    const std::vector<Filament>& filaments, const FilamentPreviewOptions& options = {});
// The same with a renderer from the registry; a clear error (kUnavailable) when `backend` is not
// registered or cannot start (no EGL device, say).
PipelineExpected<FilamentPreviewImage> render_filament_preview(
    std::string_view backend, const TexturedMesh& mesh, const MmuPainting& painting,
    const std::vector<Filament>& filaments, const FilamentPreviewOptions& options = {});

}  // namespace cs
