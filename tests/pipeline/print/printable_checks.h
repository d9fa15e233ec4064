// Independent checks of a printable toy, made only from the files a build writes (the 3MF and
// the sliced G-code), never from the pipeline code that made them printable, so that a check
// cannot agree with the fix by construction. No CGAL: Eigen, OpenCV and lib3mf only.
//
// Frame: printer millimetres, z up, the plate is z = 0 (the checks use the mesh's own lowest
// point as the plate). Meshes are closed triangle meshes; outward (counter-clockwise) winding is
// expected and detected (a negative signed volume is reported, and the checks then flip it).
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace cs::printcheck {

using Polygon2 = std::vector<Eigen::Vector2d>;  // XY, either orientation, first not repeated

struct TriangleMesh {
  Eigen::MatrixX3d V;  // vertex positions, mm
  Eigen::MatrixX3i F;  // triangles, vertex indices
};

// ---- 3MF --------------------------------------------------------------------------------------

struct Read3mf {
  TriangleMesh mesh;  // every build item's mesh, its build transform applied, in mm
  bool millimetres = false;
  int build_items = 0;
  int mesh_objects = 0;
  int textures = 0;       // texture2d resources
  int texture_width = 0;  // the first texture, decoded (0 when it does not decode)
  int texture_height = 0;
  double textured_face_share = 0.0;  // faces whose property is a 2D texture coordinate
  std::string error;                 // empty on success
};
Read3mf read_3mf_mesh(const std::filesystem::path& file);

// ---- Standing ---------------------------------------------------------------------------------

struct MassProperties {
  double volume_mm3 = 0.0;                        // signed: negative when the winding is inward
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // centre of mass of the solid (uniform density)
};
// Divergence theorem over the closed surface (volume-weighted, not the vertex mean).
MassProperties mass_properties(const TriangleMesh& mesh);

struct StandCheckOptions {
  double contact_tol_mm = 0.05;  // vertices this close to the lowest z touch the plate
  int max_rolls = 64;            // settling steps before giving up
};

struct StandCheck {
  MassProperties mass;
  double min_z = 0.0, max_z = 0.0;
  // The toy as it is in the file, set down on its lowest point.
  int contact_vertices = 0;
  Polygon2 support_hull;           // 2D convex hull of the contact vertices, counter-clockwise
  double hull_area_mm2 = 0.0;      // an upper bound of the contact area
  double contact_area_mm2 = 0.0;   // downward triangles lying in the lowest plane, projected
  double plane_tilt_deg = 0.0;     // plane fitted to the contact vertices vs the plate; NaN when
                                   // they are fewer than 3 or collinear
  double com_height_mm = 0.0;      // COM above the plate
  double com_margin_mm = 0.0;      // COM projection to the hull's boundary; negative: outside
  bool com_inside = false;         // the COM projection is inside the support hull: it stands
  double tipping_angle_deg = 0.0;  // min over hull edges of atan(margin / COM height); < 0 falls
  // The toy let go on the plate: it rolls over its convex hull about the support's edge nearest
  // the COM until the COM is over the support (quasi-static, the hull's resting facet).
  bool settled = false;
  int rolls = 0;
  double rest_tilt_deg = 0.0;           // angle between the file's z and the plate normal at rest
  double rest_tipping_angle_deg = 0.0;  // tipping angle in that resting pose
};
StandCheck stand_check(const TriangleMesh& mesh, const StandCheckOptions& options = {});

// XY triangles of the downward faces with all three vertices within `tol_mm` of the lowest z:
// the contact footprint.
std::vector<Polygon2> contact_triangles(const TriangleMesh& mesh, double tol_mm = 0.05);
// XY triangles of the downward faces (normal z < -0.5) lying wholly below `band_mm` above the
// lowest z: everything a foot that nearly touches the plate would stand on.
std::vector<Polygon2> low_underside(const TriangleMesh& mesh, double band_mm);
// Of the low underside, the faces off the plate with no vertex within `rim_mm` (in XY) of the
// contact footprint: the bottom of a foot that stops short of the plate, not the rim of a foot
// that stands on it.
std::vector<Polygon2> hovering_underside(const TriangleMesh& mesh, double band_mm,
                                         double rim_mm = 2.0);

// ---- Walls ------------------------------------------------------------------------------------

struct WallCheck {
  int faces = 0;
  double area_mm2 = 0.0;
  double thin_share = 0.0;       // area share with thickness < min_mm
  double thin_share_free = 0.0;  // the same, leaving out the faces lying on the plate (below)
  double below_95_share = 0.0;   // area share with thickness < 0.95 * min_mm
  double p1_mm = 0.0;            // area-weighted 1st percentile of the thickness
  double p1_free_mm = 0.0;       // the same, without the faces on the plate
  double median_mm = 0.0;
  double thinnest_mm = 0.0;
  Eigen::Vector3d thinnest_at = Eigen::Vector3d::Zero();  // centroid of the thinnest face
  double miss_share = 0.0;  // area share whose inward ray hit nothing (an open mesh)
  // The largest connected patch (faces sharing a vertex) thinner than min_mm, off the plate:
  // a rounded tip's apex is a small cap, a wall that is too thin a large patch.
  double largest_thin_patch_mm2 = 0.0;
  Eigen::Vector3d largest_thin_patch_at = Eigen::Vector3d::Zero();  // its area-weighted centre
};
// Local thickness: from every face centroid, the distance along the inward normal to the first
// surface hit (Möller–Trumbore over a bounding-volume hierarchy). Faces lying on the plate
// (within 0.05 mm of the lowest z) are supported by it over their whole area; their ray measures
// the wedge above the contact rim, so `*_free` leaves them out.
WallCheck wall_check(const TriangleMesh& mesh, double min_mm);
// Per-face thickness as above (infinity where the ray misses, NaN for degenerate faces).
std::vector<double> face_thickness(const TriangleMesh& mesh);

// ---- G-code (PrusaSlicer) ---------------------------------------------------------------------

struct Extrusion {
  Eigen::Vector2d a, b;  // XY, mm
  double z = 0.0;        // the layer's print z (";Z:"), else the nozzle's Z
  double width = 0.45;   // ";WIDTH:" (0.45 mm when the file has none)
  bool support = false;  // ";TYPE:Support material" or ";TYPE:Support material interface"
  std::string type;      // the ";TYPE:" in force
};
struct Gcode {
  std::vector<Extrusion> extrusions;  // moves that extrude and travel in XY
  double first_layer_z = 0.0;         // lowest z with an extrusion
  int lines = 0;
  std::string error;
};
Gcode parse_gcode(std::string_view text);
Gcode read_gcode(const std::filesystem::path& file);

struct Coverage {
  double region_mm2 = 0.0;   // area of the region's polygons (exact; they must not overlap)
  double share = 0.0;        // share of the region's raster cells under a first-layer bead
  double covered_mm2 = 0.0;  // share * region_mm2 (the raster's edge cells do not inflate it)
  int moves = 0;             // first-layer model extrusions (not support, not custom G-code)
};
// Rasterises the first layer's extrusion beads (width and round ends) into a `cell_mm` grid
// and measures how much of `region` they cover.
Coverage first_layer_coverage(const Gcode& gcode, const std::vector<Polygon2>& region,
                              double cell_mm = 0.1);

struct SupportOver {
  int moves = 0;                  // support moves with a point over the region
  double length_mm = 0.0;         // support bead length over the region
  double support_total_mm = 0.0;  // all support bead length at or below up_to_z
  Eigen::Vector2d first_at = Eigen::Vector2d::Zero();
};
// Support material in the layers at or below `up_to_z_mm` that lies over `region` shrunk by
// `erode_mm` (so that support beside a foot is not counted as under it).
SupportOver support_over_region(const Gcode& gcode, const std::vector<Polygon2>& region,
                                double up_to_z_mm, double erode_mm = 0.2, double cell_mm = 0.1);

double polygon_area(const Polygon2& polygon);  // absolute

// ---- PrusaSlicer ------------------------------------------------------------------------------

struct CommandResult {
  int status = -1;     // the exit status (128 + signal when killed)
  std::string output;  // standard output and error together
};
CommandResult run_command(const std::string& command);
// $CS_PRUSA_SLICER, else prusa-slicer on the PATH; empty when there is none.
std::string find_prusa_slicer();
// `prusa-slicer --info MODEL` (no display needed).
CommandResult prusa_info(const std::string& slicer, const std::filesystem::path& model);
// A number from `--info` output ("size_z = 80.000000"); NaN when the key is missing.
double prusa_info_value(const std::string& info, const std::string& key);
// Slices MODEL where it lies (--dont-arrange) with automatic supports switched on, with
// `profile_ini` (an FDM profile; its supports print with the current filament), into `gcode`.
CommandResult prusa_slice_with_supports(const std::string& slicer,
                                        const std::filesystem::path& model,
                                        const std::filesystem::path& profile_ini,
                                        const std::filesystem::path& gcode);

}  // namespace cs::printcheck
