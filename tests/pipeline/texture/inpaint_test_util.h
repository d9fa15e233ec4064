// Generated surfaces with known textures for the inpainting tests, benchmark and docs images:
// meshes (sphere, torus, creature-like blob), procedural colour fields on them, an atlas baked
// from a field, a hole cut out of it, and the measurements (PSNR, SSIM, stripe period, seam).
#pragma once

#include "pipeline/core/textured_mesh.h"

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cs::testing {

// Colour (BGR, 0..255) at a drawing-frame point of the surface.
using ColourField = std::function<cv::Vec3f(const Eigen::Vector3d&)>;

TriMesh icosphere(int subdivisions, double radius);
TriMesh torus(int major_segments, int minor_segments, double major_radius, double minor_radius);
// A sphere stretched into a body with a head bump and four stubby legs (closed, genus 0).
TriMesh creature_blob(int subdivisions, double radius);
// The same shape from any unit sphere mesh (e.g. cube_sphere for vertex counts between levels).
TriMesh creature_shape(TriMesh unit_sphere, double radius);
// A normalised cube, n x n quads per side, projected to the sphere: 6 n^2 + 2 vertices.
TriMesh cube_sphere(int n, double radius);

// Stripes across `direction` with the given period (drawing-frame units), soft edges.
ColourField stripes(const Eigen::Vector3d& direction, double period);
// Round spots of `spot_radius` centred on a regular 3D lattice of spacing `spacing` (a pattern
// that the surroundings of a hole predict, so that ground truth can judge the fill).
ColourField spots(double spacing, double spot_radius);

// Bakes `field` into a size x size atlas; charts fill the top rows, leaving `free_rows` at the
// bottom free (returned in free_rect) for inpainting charts.
TexturedMesh bake(const TriMesh& mesh, const ColourField& field, int size, int free_rows,
                  cv::Rect* free_rect);

// Flags faces whose centroid lies within `radius` of `center` and paints their texels magenta
// (so that reading them shows).
void cut_hole(TexturedMesh& mesh, const Eigen::Vector3d& center, double radius);

struct RegionQuality {
  double psnr = 0;  // dB, RGB, over the target faces' texels
  double ssim = 0;  // mean SSIM of luminance inside the target charts
  int texels = 0;
};
// Compares the texels of the flagged faces with `field` (ground truth).
RegionQuality region_quality(const TexturedMesh& result, const ColourField& field);

// Dominant period of luminance along `direction` over the target texels (search in
// [0.5, 1.5] x expected), and its amplitude relative to the ground truth's.
struct StripeFit {
  double period = 0;
  double relative_amplitude = 0;
};
StripeFit stripe_period(const TexturedMesh& result, const ColourField& field,
                        const Eigen::Vector3d& direction, double expected_period);

// Mean |colour difference| / distance (L*a*b* per unit) across target-source edges, and across
// source-source edges.
struct SeamMeasure {
  double boundary = 0;
  double source = 0;
};
SeamMeasure seam_gradient(const TexturedMesh& result);

// The quality scenes (sphere, torus, creature x stripes, spots): a surface, a known texture, the
// hole to cut and a view direction onto it. Shared by the tests and the docs images.
struct InpaintScene {
  std::string name;
  TriMesh mesh;
  ColourField field;
  Eigen::Vector3d hole_center;
  double hole_radius;
  Eigen::Vector3d view;
  Eigen::Vector3d stripe_direction = Eigen::Vector3d::Zero();  // zero for spots
  double stripe_period = 0;
};
std::vector<InpaintScene> inpaint_scenes();

// Orthographic view along -view_dir (BGR image), texture-mapped, for the docs images.
cv::Mat render_view(const TexturedMesh& mesh, const Eigen::Vector3d& view_dir, int size);

}  // namespace cs::testing
