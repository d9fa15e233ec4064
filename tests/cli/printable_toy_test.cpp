// `creatureshop build --printer ...` as a black box (contract cli.md, issue #15): the printable
// toy in creature.3mf is checked only through the files, by the independent checks of
// tests/pipeline/print/printable_checks.h, never by the code that made it printable. For the
// bundled pig, two real children's drawings (shared/testdata/amateur-drawings) and two creatures
// drawn here (a quadruped seen from above, a frontal biped on small feet):
//   - the build exits 0 and report.json has the contract's print block;
//   - the toy stands: settled on the plate it rests within 3 degrees of its printed pose, the
//     plane of its contact is within 3 degrees of the plate, its tipping angle is at least 10
//     degrees and within 2 degrees of the reported one;
//   - it is --print-height-mm high (base included) with its lowest point on z = 0;
//   - no wall is under the printer's minimum beyond 0.5 % of the area (rounded tips) or in a
//     connected patch larger than 2 pi min^2, and the 1st percentile of the thickness is at
//     least 95 % of the minimum (own ray cast);
//   - the 3MF keeps its texture and PrusaSlicer calls it manifold; sliced with automatic
//     supports it gets no support under its base (over its contact, or under a foot that stops
//     within 1 mm of the plate) and its first layer covers at least 90 % of the reported
//     contact area (and of its own).
// Every measured number is printed and recorded as a test property. A failed case keeps its
// outputs in build/test_outputs/printable/.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/pipeline/print/printable_checks.h"

namespace {

namespace fs = std::filesystem;
namespace pc = cs::printcheck;
using nlohmann::json;

const fs::path kBinary = fs::path(CS_BINARY_DIR) / "bin" / "creatureshop";
const fs::path kProfile =
    fs::path(CS_SOURCE_DIR) / "printer_link" / "profiles" / "creatureshop_marlin_mmu5.ini";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// The design rules of issue #15, written here rather than taken from the pipeline.
double printer_min_wall_mm(const std::string& printer) {
  if (printer == "polyjet") return 1.0;
  if (printer == "binder-jet") return 3.0;
  return 1.2;  // fdm, 0.4 mm nozzle
}

// Thresholds, and why.
constexpr double kMaxRestTiltDeg = 3.0;       // issue 8: resting facet within 3 degrees
constexpr double kMinTippingDeg = 10.0;       // issue 3: tipping angle >= 10 in every direction
constexpr double kTippingAgreementDeg = 2.0;  // own hull + COM vs the report's
constexpr double kHeightTolMm = 0.5;          // height including the base
constexpr double kMaxThinShare = 0.005;       // the apex of a rounded tip; plate faces left out
constexpr double kP1OfMinimum = 0.95;
// A conical tip of half-angle a is thinner than the minimum m by its normal ray (s tan 2a at
// slant distance s) only on a cap of pi m^2 sin a / tan^2 2a: 0.2..1.3 pi m^2 for a = 30..10
// degrees, none at all for a rounded tip of diameter >= m. A thin patch larger than 2 pi m^2 is
// a wall or flap that is too thin, however small its share of the whole toy.
constexpr double kMaxThinPatchPerMin2 = 2 * kPi;
constexpr double kMinFirstLayerCover = 0.90;  // issue 8: of the reported contact area
constexpr double kContactAgreement = 0.10;    // own contact triangles vs the report's area
constexpr double kUndersideBandMm = 1.0;      // a foot this close to the plate should stand on it
constexpr double kBedX = 250, kBedY = 210;    // the FDM profile's bed

// The shared test data lives outside the repository: $CS_TESTDATA_DIR, else ../shared beside
// the clone (CI), else /work/shared.
fs::path testdata_dir() {
  if (const char* env = std::getenv("CS_TESTDATA_DIR")) return env;
  const fs::path beside = fs::path(CS_SOURCE_DIR).parent_path() / "shared" / "testdata";
  if (fs::exists(beside)) return beside;
  return "/work/shared/testdata";
}

// ---- Creatures drawn here ----------------------------------------------------------------------

using Outline = std::vector<cv::Point2d>;

Outline ellipse(double cu, double cv, double au, double av, int n = 48) {
  Outline o;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    o.emplace_back(std::round(cu + au * std::cos(t)), std::round(cv + av * std::sin(t)));
  }
  return o;
}

Outline mirrored_u(const Outline& o, double width) {
  Outline m;
  for (auto it = o.rbegin(); it != o.rend(); ++it) m.emplace_back(width - it->x, it->y);
  return m;
}

struct DrawnPart {
  json annotation;  // everything but the outline
  Outline outline;
  cv::Scalar colour;  // BGR
};

// Paints the parts back to front (the order given) with a dark crayon outline and writes the
// drawing and its annotation file (parts in `order`, the contract's creation order).
void write_creature(const fs::path& dir, int width, int height, const std::vector<DrawnPart>& parts,
                    const std::vector<int>& paint_order) {
  cv::Mat drawing(height, width, CV_8UC3, cv::Scalar(236, 244, 246));
  for (int i : paint_order) {
    std::vector<cv::Point> poly;
    for (const auto& p : parts[static_cast<std::size_t>(i)].outline)
      poly.emplace_back(static_cast<int>(p.x), static_cast<int>(p.y));
    cv::fillPoly(drawing, std::vector<std::vector<cv::Point>>{poly},
                 parts[static_cast<std::size_t>(i)].colour, cv::LINE_AA);
    cv::polylines(drawing, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(60, 40, 40),
                  3, cv::LINE_AA);
  }
  ASSERT_TRUE(cv::imwrite((dir / "drawing.png").string(), drawing));
  json doc = {{"format", "creatureshop.annotations"},
              {"version", 1},
              {"image", {{"width", width}, {"height", height}}},
              {"parts", json::array()}};
  for (const auto& part : parts) {
    json a = part.annotation;
    a["outline"] = json::array();
    for (const auto& p : part.outline) a["outline"].push_back({p.x, p.y});
    doc["parts"].push_back(a);
  }
  std::ofstream(dir / "annotations.json") << doc.dump(1);
}

json part(const char* name) { return {{"name", name}}; }

// A four-legged animal seen from above at a 22 degree pitch, in profile: the far legs' feet end
// 40 px higher in the drawing than the near legs' (305 vs 345), so the drawing's up is not the
// animal's. Its true up in the drawing frame is (0, cos 22, sin 22): seen from above, up points
// partly toward the viewer (+Z); its symmetry plane's normal is (0, -sin 22, cos 22).
void write_quadruped_from_above(const fs::path& dir) {
  const cv::Scalar pink(170, 160, 240), dark_pink(140, 120, 220), far(120, 110, 190);
  std::vector<DrawnPart> parts;
  json body = part("body");
  body["symmetry"] = {{"direction", {0, 1}}, {"angle_deg", 22}};
  parts.push_back({body, ellipse(300, 190, 170, 80), pink});
  json head = part("head");
  head["attach_to"] = "body";
  parts.push_back({head, ellipse(490, 130, 70, 60), pink});
  const auto leg = [](double u0, double u1, double v0, double v1) {
    return Outline{{u0, v0}, {u1, v0}, {u1 - 2, v1}, {u0 + 2, v1}};
  };
  json fn = part("leg_front_near"), bn = part("leg_back_near");
  fn["attach_to"] = "body";
  bn["attach_to"] = "body";
  json ff = part("leg_front_far"), bf = part("leg_back_far");
  ff["mirror_of"] = "leg_front_near";
  bf["mirror_of"] = "leg_back_near";
  parts.push_back({fn, leg(350, 395, 200, 345), dark_pink});
  parts.push_back({ff, leg(400, 440, 170, 305), far});
  parts.push_back({bn, leg(170, 215, 200, 345), dark_pink});
  parts.push_back({bf, leg(220, 260, 170, 305), far});
  json en = part("ear_near"), ef = part("ear_far");
  en["attach_to"] = "head";
  ef["mirror_of"] = "ear_near";
  parts.push_back({en, ellipse(472, 62, 15, 22, 24), dark_pink});
  parts.push_back({ef, ellipse(525, 68, 14, 22, 24), far});
  write_creature(dir, 640, 420, parts, {3, 5, 7, 0, 1, 6, 2, 4});
}

// A frontal two-legged figure (body and head planes turned 80 degrees, as the real drawings'
// annotations are) on two thin legs with small feet: it cannot stand alone.
void write_frontal_biped(const fs::path& dir) {
  constexpr int kW = 420;
  const cv::Scalar shirt(200, 140, 60), skin(170, 200, 240), trousers(90, 60, 50),
      shoes(40, 40, 160);
  std::vector<DrawnPart> parts;
  json body = part("body");
  body["symmetry"] = {{"direction", {1, 0}}, {"angle_deg", 80}};
  body["midline"] = {{210, 190}, {210, 300}, {210, 410}};
  parts.push_back({body, ellipse(210, 300, 75, 110), shirt});
  json head = part("head");
  head["symmetry"] = {{"direction", {1, 0}}, {"angle_deg", 80}};
  head["landmarks"] = {{{185, 130}, {235, 130}}};
  head["attach_to"] = "body";
  parts.push_back({head, ellipse(210, 140, 65, 62), skin});
  const Outline arm = {{155, 235}, {165, 255}, {80, 330}, {68, 316}};
  const Outline leg = {{180, 380}, {200, 380}, {199, 546}, {181, 546}};
  const Outline foot = ellipse(184, 550, 22, 10, 24);
  const auto side = [](const char* name, const char* parent, int direction_u) {
    json p = part(name);
    p["attach_to"] = parent;
    p["symmetry"] = {{"direction", {direction_u, 1 - direction_u}}, {"angle_deg", 0}};
    return p;
  };
  parts.push_back({side("arm_left", "body", 0), arm, shirt});
  parts.push_back({side("arm_right", "body", 0), mirrored_u(arm, kW), shirt});
  parts.push_back({side("leg_left", "body", 1), leg, trousers});
  parts.push_back({side("leg_right", "body", 1), mirrored_u(leg, kW), trousers});
  json fl = part("foot_left"), fr = part("foot_right");
  fl["attach_to"] = "leg_left";
  fr["attach_to"] = "leg_right";
  parts.push_back({fl, foot, shoes});
  parts.push_back({fr, mirrored_u(foot, kW), shoes});
  write_creature(dir, kW, 640, parts, {4, 5, 6, 7, 0, 2, 3, 1});
}

// ---- One case ----------------------------------------------------------------------------------

struct PrintCase {
  const char* creature;
  const char* printer;
  double height_mm;
};

void PrintTo(const PrintCase& c, std::ostream* os) {
  *os << c.creature << " --printer " << c.printer << " --print-height-mm " << c.height_mm;
}

std::string case_name(const ::testing::TestParamInfo<PrintCase>& info) {
  std::string name = std::string(info.param.creature) + "_" + info.param.printer;
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A number at a JSON path; NaN when it is missing or not a number.
double number_at(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return kNaN;
    at = &(*at)[key];
  }
  return at->is_number() ? at->get<double>() : kNaN;
}

std::string fmt(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

class PrintableToy : public ::testing::TestWithParam<PrintCase> {
 protected:
  void SetUp() override {
    dir = fs::path(CS_BINARY_DIR) / "test_outputs" / "printable" /
          (case_name({GetParam(), 0}) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (HasFailure())
      std::cout << "outputs kept in " << dir << "\n";
    else
      fs::remove_all(dir);
  }

  // The drawing and annotations of the case; false (and a reason) when its data is absent.
  bool inputs(fs::path& image, fs::path& annotations, std::string& why) {
    const std::string c = GetParam().creature;
    if (c == "pig") {
      image = fs::path(CS_SOURCE_DIR) / "examples" / "pig" / "drawing.png";
      annotations = image.parent_path() / "annotations.json";
    } else if (c == "char1" || c == "char3") {
      const fs::path d = testdata_dir() / "amateur-drawings" / c;
      image = d / "texture.png";
      annotations = d / "annotations.json";
    } else {
      const fs::path d = dir / "drawn";
      fs::create_directories(d);
      if (c == "quadruped_from_above") write_quadruped_from_above(d);
      if (c == "frontal_biped") write_frontal_biped(d);
      image = d / "drawing.png";
      annotations = d / "annotations.json";
    }
    why = image.string() + " is not on this machine";
    return fs::exists(image) && fs::exists(annotations);
  }

  int build(const fs::path& image, const fs::path& annotations, std::string& err) {
    const fs::path err_file = dir / "stderr.txt";
    const std::string cmd = "'" + kBinary.string() + "' build --image '" + image.string() +
                            "' --annotations '" + annotations.string() + "' --out '" +
                            (dir / "out").string() + "' --printer " + GetParam().printer +
                            " --print-height-mm " + fmt(GetParam().height_mm, 1) +
                            " --no-inpaint --quiet 2> '" + err_file.string() + "'";
    const int raw = std::system(cmd.c_str());
    err = read_text(err_file);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  }

  void record(const std::string& key, double value) {
    RecordProperty(key, fmt(value, 4));
    summary << " " << key << "=" << fmt(value, 3);
  }

  void check_print_block(const json& report);
  void check_size(const pc::Read3mf& toy, const json& report);
  void check_stands(const pc::Read3mf& toy, const json& report);
  void check_walls(const pc::Read3mf& toy);
  void check_texture_and_manifold(const pc::Read3mf& toy, const std::string& slicer);
  void check_slicing(const pc::Read3mf& toy, const json& report, const std::string& slicer);

  fs::path dir;
  std::ostringstream summary;
};

void PrintableToy::check_print_block(const json& report) {
  ASSERT_TRUE(report.contains("print") && report["print"].is_object()) << report.dump(1);
  const json& p = report["print"];
  EXPECT_TRUE(p.contains("printer") && p["printer"] == GetParam().printer) << p.dump();
  ASSERT_TRUE(p.contains("up") && p["up"].is_array() && p["up"].size() == 3 &&
              p["up"][0].is_number() && p["up"][1].is_number() && p["up"][2].is_number())
      << p.dump();
  const Eigen::Vector3d up(p["up"][0].get<double>(), p["up"][1].get<double>(),
                           p["up"][2].get<double>());
  EXPECT_NEAR(up.norm(), 1.0, 1e-3) << p.dump();
  // Upright, not on its back: the toy's up is within 45 degrees of the drawing's up (Y).
  const double from_drawing_up = std::acos(std::clamp(up.normalized().y(), -1.0, 1.0)) * 180 / kPi;
  record("up_from_drawing_y_deg", from_drawing_up);
  EXPECT_LT(from_drawing_up, 45.0) << "up " << up.transpose();
  if (std::string(GetParam().creature) == "quadruped_from_above") {
    const Eigen::Vector3d truth(0, std::cos(22 * kPi / 180), std::sin(22 * kPi / 180));
    record("up_from_drawn_truth_deg",
           std::acos(std::clamp(up.normalized().dot(truth), -1.0, 1.0)) * 180 / kPi);
  }
  for (const char* key :
       {"height_mm", "rest_tilt_deg", "tipping_angle_deg", "thickened_area_share"})
    EXPECT_FALSE(std::isnan(number_at(p, {key}))) << key << " in " << p.dump();
  for (const char* key : {"cut_mm", "contact_area_mm2"})
    EXPECT_FALSE(std::isnan(number_at(p, {"base", key}))) << "base." << key << " in " << p.dump();
  const bool has_plinth = p.contains("base") && p["base"].is_object() &&
                          p["base"].contains("plinth") && p["base"]["plinth"].is_boolean();
  EXPECT_TRUE(has_plinth) << p.dump();
  for (const char* key : {"before", "after"})
    EXPECT_FALSE(std::isnan(number_at(p, {"min_wall_mm", key}))) << key << " in " << p.dump();
  EXPECT_TRUE(p.contains("small_parts") && p["small_parts"].is_array()) << p.dump();
  EXPECT_TRUE(p.contains("colour") && p["colour"].is_object() && p["colour"].contains("profile") &&
              p["colour"]["profile"].is_string())
      << p.dump();
  EXPECT_FALSE(std::isnan(number_at(p, {"colour", "mean_dE_to_gamut"}))) << p.dump();
  const double share = number_at(p, {"thickened_area_share"});
  EXPECT_TRUE(share >= 0 && share <= 1) << share;
  // Issue 2: the cut is at most 3 mm at 80 mm height.
  const double cut = number_at(p, {"base", "cut_mm"});
  record("report_cut_mm", cut);
  EXPECT_LE(cut, 3.0 * GetParam().height_mm / 80.0 + 1e-6);
  EXPECT_GE(cut, 0.0);
  // The report's own minimum is recorded, not asserted: at a rounded tip's apex any measure of
  // thickness goes to zero; the independent wall check below decides.
  record("report_min_wall_before_mm", number_at(p, {"min_wall_mm", "before"}));
  record("report_min_wall_after_mm", number_at(p, {"min_wall_mm", "after"}));
  record("report_plinth", has_plinth && p["base"]["plinth"].get<bool>() ? 1 : 0);
}

void PrintableToy::check_size(const pc::Read3mf& toy, const json& report) {
  const Eigen::Vector3d lo = toy.mesh.V.colwise().minCoeff(), hi = toy.mesh.V.colwise().maxCoeff();
  record("height_mm", hi.z() - lo.z());
  EXPECT_TRUE(toy.millimetres);
  EXPECT_NEAR(lo.z(), 0.0, 1e-3) << "the lowest point is not on the plate";
  EXPECT_NEAR(hi.z() - lo.z(), GetParam().height_mm, kHeightTolMm) << summary.str();
  EXPECT_NEAR(number_at(report, {"print", "height_mm"}), hi.z() - lo.z(), kHeightTolMm);
  EXPECT_TRUE(lo.x() >= 0 && lo.y() >= 0 && hi.x() <= kBedX && hi.y() <= kBedY)
      << "not on the 250 x 210 plate: " << lo.transpose() << " .. " << hi.transpose();
}

void PrintableToy::check_stands(const pc::Read3mf& toy, const json& report) {
  const pc::StandCheck s = pc::stand_check(toy.mesh);
  record("volume_mm3", s.mass.volume_mm3);
  record("contact_vertices", s.contact_vertices);
  record("plane_tilt_deg", s.plane_tilt_deg);
  record("rest_tilt_deg", s.rest_tilt_deg);
  record("rolls", s.rolls);
  record("tipping_angle_deg", s.tipping_angle_deg);
  record("report_tipping_angle_deg", number_at(report, {"print", "tipping_angle_deg"}));
  record("com_height_mm", s.com_height_mm);
  record("com_margin_mm", s.com_margin_mm);
  record("hull_area_mm2", s.hull_area_mm2);
  record("contact_area_mm2", s.contact_area_mm2);
  record("report_contact_area_mm2", number_at(report, {"print", "base", "contact_area_mm2"}));
  const std::string numbers = summary.str();
  EXPECT_GT(s.mass.volume_mm3, 0) << "inward winding " << numbers;
  EXPECT_TRUE(s.com_inside) << "the COM is outside the support: it falls." << numbers;
  EXPECT_TRUE(s.settled) << numbers;
  EXPECT_LE(s.rest_tilt_deg, kMaxRestTiltDeg) << numbers;
  // NaN (fewer than 3 or collinear contacts) fails too: a toy needs a contact polygon.
  EXPECT_LE(s.plane_tilt_deg, kMaxRestTiltDeg) << numbers;
  EXPECT_GE(s.tipping_angle_deg, kMinTippingDeg) << numbers;
  EXPECT_NEAR(s.tipping_angle_deg, number_at(report, {"print", "tipping_angle_deg"}),
              kTippingAgreementDeg)
      << numbers;
  EXPECT_LE(number_at(report, {"print", "rest_tilt_deg"}), kMaxRestTiltDeg) << numbers;
  const double reported = number_at(report, {"print", "base", "contact_area_mm2"});
  EXPECT_NEAR(s.contact_area_mm2, reported, kContactAgreement * reported) << numbers;
  EXPECT_LE(s.contact_area_mm2, s.hull_area_mm2 + 1e-6) << numbers;
}

void PrintableToy::check_walls(const pc::Read3mf& toy) {
  const double min_mm = printer_min_wall_mm(GetParam().printer);
  const pc::WallCheck w = pc::wall_check(toy.mesh, min_mm);
  record("wall_min_rule_mm", min_mm);
  record("wall_thin_share", w.thin_share);
  record("wall_thin_share_off_plate", w.thin_share_free);
  record("wall_p1_mm", w.p1_mm);
  record("wall_p1_off_plate_mm", w.p1_free_mm);
  record("wall_median_mm", w.median_mm);
  record("wall_thinnest_mm", w.thinnest_mm);
  record("wall_miss_share", w.miss_share);
  record("wall_largest_thin_patch_mm2", w.largest_thin_patch_mm2);
  std::ostringstream where;
  where << summary.str() << " thinnest at " << w.thinnest_at.transpose()
        << ", largest thin patch at " << w.largest_thin_patch_at.transpose();
  EXPECT_LT(w.thin_share_free, kMaxThinShare) << where.str();
  EXPECT_GE(w.p1_free_mm, kP1OfMinimum * min_mm) << where.str();
  EXPECT_LE(w.largest_thin_patch_mm2, kMaxThinPatchPerMin2 * min_mm * min_mm) << where.str();
  EXPECT_LT(w.miss_share, 0.001) << "inward rays that hit nothing: the mesh is open" << where.str();
}

void PrintableToy::check_texture_and_manifold(const pc::Read3mf& toy, const std::string& slicer) {
  record("textures", toy.textures);
  record("textured_face_share", toy.textured_face_share);
  EXPECT_EQ(toy.mesh_objects, 1);
  EXPECT_GE(toy.textures, 1);
  EXPECT_GT(toy.texture_width, 0) << "the texture does not decode";
  EXPECT_GE(toy.textured_face_share, 0.99) << summary.str();
  if (slicer.empty()) return;
  const pc::CommandResult info = pc::prusa_info(slicer, dir / "out" / "creature.3mf");
  EXPECT_NE(info.output.find("manifold = yes"), std::string::npos) << info.output;
  EXPECT_NEAR(pc::prusa_info_value(info.output, "size_z"), GetParam().height_mm, kHeightTolMm)
      << info.output;
}

void PrintableToy::check_slicing(const pc::Read3mf& toy, const json& report,
                                 const std::string& slicer) {
  const fs::path gcode = dir / "creature.gcode";
  const pc::CommandResult sliced =
      pc::prusa_slice_with_supports(slicer, dir / "out" / "creature.3mf", kProfile, gcode);
  ASSERT_EQ(sliced.status, 0) << sliced.output;
  const pc::Gcode g = pc::read_gcode(gcode);
  ASSERT_EQ(g.error, "");
  const std::vector<pc::Polygon2> contact = pc::contact_triangles(toy.mesh);
  const double band_z = kUndersideBandMm + g.first_layer_z;
  const pc::Coverage cover = pc::first_layer_coverage(g, contact);
  const pc::SupportOver on_contact = pc::support_over_region(g, contact, band_z);
  const pc::SupportOver hovering =
      pc::support_over_region(g, pc::hovering_underside(toy.mesh, kUndersideBandMm), band_z);
  const pc::SupportOver rim =
      pc::support_over_region(g, pc::low_underside(toy.mesh, kUndersideBandMm), band_z);
  const double reported = number_at(report, {"print", "base", "contact_area_mm2"});
  record("first_layer_covered_mm2", cover.covered_mm2);
  record("first_layer_share_of_contact", cover.share);
  record("first_layer_share_of_report", cover.covered_mm2 / reported);
  record("support_over_contact_mm", on_contact.length_mm);
  record("support_under_hovering_feet_mm", hovering.length_mm);
  // Reported, not asserted: support beside the contact under a base rim that overhangs within
  // 1 mm of the plate (a rounded foot cut too shallow; see printable_checks_test).
  record("support_at_base_rim_mm", rim.length_mm);
  record("support_in_low_layers_mm", rim.support_total_mm);
  std::ostringstream numbers;
  numbers << summary.str() << " support over the contact from " << on_contact.first_at.transpose()
          << ", under a hovering foot from " << hovering.first_at.transpose();
  EXPECT_GE(cover.covered_mm2, kMinFirstLayerCover * reported) << numbers.str();
  EXPECT_GE(cover.share, kMinFirstLayerCover) << numbers.str();
  EXPECT_EQ(on_contact.moves, 0) << numbers.str();
  EXPECT_EQ(hovering.moves, 0) << numbers.str();
}

TEST_P(PrintableToy, StandsHasNoThinWallsAndSlicesWithoutSupportUnderItsBase) {
  ASSERT_TRUE(fs::exists(kBinary)) << kBinary;
  fs::path image, annotations;
  std::string why, err;
  if (!inputs(image, annotations, why)) GTEST_SKIP() << why;
  const int status = build(image, annotations, err);
  ASSERT_EQ(status, 0) << err;
  const json report = json::parse(read_text(dir / "out" / "report.json"), nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << "report.json does not parse";
  summary << GetParam().creature << " " << GetParam().printer << ":";
  check_print_block(report);
  const pc::Read3mf toy = pc::read_3mf_mesh(dir / "out" / "creature.3mf");
  ASSERT_EQ(toy.error, "");
  check_size(toy, report);
  check_stands(toy, report);
  check_walls(toy);
  const std::string slicer = pc::find_prusa_slicer();
  check_texture_and_manifold(toy, slicer);
  if (!slicer.empty()) check_slicing(toy, report, slicer);
  std::cout << summary.str() << (slicer.empty() ? " (prusa-slicer not installed)" : "") << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    Creatures, PrintableToy,
    ::testing::Values(PrintCase{"pig", "fdm", 80}, PrintCase{"pig", "polyjet", 80},
                      PrintCase{"pig", "binder-jet", 80}, PrintCase{"char1", "fdm", 80},
                      PrintCase{"char3", "fdm", 70}, PrintCase{"quadruped_from_above", "fdm", 80},
                      PrintCase{"frontal_biped", "fdm", 80}),
    case_name);

}  // namespace
