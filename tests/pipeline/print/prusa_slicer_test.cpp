// The painted 3MF, the slicer child process and the round trip through PrusaSlicer: it
// slices the painted toy with the shipped profile and selects exactly the filaments painted;
// a face split into four puts the filament on the right quarter; the sliced job streams to
// the simulated Marlin with nothing lost or repeated. The slicer tests skip when
// prusa-slicer is not installed (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "pipeline/export/print_transform.h"
#include "pipeline/print/filament_quantisation.h"
#include "pipeline/print/mmu_3mf_writer.h"
#include "pipeline/print/mmu_painting.h"
#include "pipeline/print/prusa_slicer.h"
#include "printer_link/marlin_streamer.h"
#include "printer_link/sim/fake_usb_backend.h"
#include "printer_link/sim/marlin_simulator.h"
#include "tests/pipeline/print/generated_toy.h"

using namespace cs;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const std::string kProfile =
    std::string(CS_SOURCE_DIR) + "/printer_link/profiles/creatureshop_marlin_mmu5.ini";

bool have_prusa_slicer() { return ::access("/usr/bin/prusa-slicer", X_OK) == 0; }

struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() /
           ("cs_print_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

std::string read_zip_entry(const std::string& zip_path, const char* name) {
  int err = 0;
  zip_t* zip = zip_open(zip_path.c_str(), ZIP_RDONLY, &err);
  if (!zip) return {};
  std::string content;
  if (zip_file_t* f = zip_fopen(zip, name, 0)) {
    char buf[65536];
    zip_int64_t n;
    while ((n = zip_fread(f, buf, sizeof buf)) > 0)
      content.append(buf, static_cast<std::size_t>(n));
    zip_fclose(f);
  }
  zip_close(zip);
  return content;
}

std::string write_script(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "fake_slicer.sh";
  std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
  fs::permissions(p, fs::perms::owner_all);
  return p.string();
}

// The 20 mm painted toy in print millimetres, written as a 3MF.
struct PaintedToy {
  TriMesh print_mesh;
  MmuPainting painting;
  std::set<int> filaments_used;
};
PaintedToy paint_toy(int cells, double height_mm) {
  const TexturedMesh toy = cs::testing::make_toy_cube(cells, 128);
  const PrintTransform t = print_transform(toy.mesh.V, {height_mm, {125, 105}});
  FilamentQuantisationOptions q;
  q.mm_per_unit = t.scale;
  const auto quantisation = quantise_to_filaments(toy, cs::testing::toy_filaments(), q);
  MmuPaintingOptions p;
  p.mm_per_unit = t.scale;
  PaintedToy out;
  out.painting = paint_filaments(toy, cs::testing::toy_filaments(), quantisation, p);
  out.print_mesh = to_print_frame(toy.mesh, t);
  for (int f : quantisation.face_filament) out.filaments_used.insert(f);
  return out;
}

}  // namespace

TEST(Mmu3mf, WritesEveryTriangleWithItsCode) {
  TempDir dir;
  const PaintedToy toy = paint_toy(6, 20);
  const std::string path = (dir.path / "painted.3mf").string();
  ASSERT_EQ(write_mmu_3mf(path, toy.print_mesh, toy.painting.face_code), "");
  const std::string model = read_zip_entry(path, "3D/3dmodel.model");
  ASSERT_FALSE(model.empty());
  EXPECT_FALSE(read_zip_entry(path, "[Content_Types].xml").empty());
  EXPECT_FALSE(read_zip_entry(path, "_rels/.rels").empty());
  std::size_t count = 0, pos = 0;
  while ((pos = model.find("slic3rpe:mmu_segmentation=\"", pos)) != std::string::npos) {
    ++count;
    ++pos;
  }
  EXPECT_EQ(count, static_cast<std::size_t>(toy.print_mesh.F.rows()));
  EXPECT_NE(model.find("unit=\"millimeter\""), std::string::npos);
  EXPECT_NE(model.find("xmlns:slic3rpe=\"http://schemas.slic3r.org/3mf/2017/06\""),
            std::string::npos);
  // Bad input is refused and leaves no file.
  std::vector<std::string> short_codes(3, "4");
  EXPECT_NE(write_mmu_3mf((dir.path / "bad.3mf").string(), toy.print_mesh, short_codes), "");
  EXPECT_FALSE(fs::exists(dir.path / "bad.3mf"));
}

TEST(PrusaSlicerRun, ReadsTimeAndFilamentFromGcode) {
  EXPECT_DOUBLE_EQ(parse_prusa_duration("3h 50m 48s"), 3 * 3600 + 50 * 60 + 48);
  EXPECT_DOUBLE_EQ(parse_prusa_duration(" 1d 2h 3m 4s"), 93784);
  EXPECT_DOUBLE_EQ(parse_prusa_duration("42s"), 42);
  EXPECT_LT(parse_prusa_duration("soon"), 0);
  const GcodeStats s = read_gcode_stats(
      "G28 ; home\nT0\nG1 X1 E1\nT1\nG1 X2 E1\nT1\nT0\n"
      "; filament used [mm] = 100.50, 20.25\n; filament used [g] = 0.30, 0.06\n"
      "; total filament used [g] = 0.36\n"
      "; estimated printing time (normal mode) = 1h 2m 3s\n");
  EXPECT_EQ(s.tool_changes, 2);
  EXPECT_EQ(s.tools_used, (std::vector<int>{0, 1}));
  EXPECT_EQ(s.command_lines, 7);
  EXPECT_EQ(s.filament_mm, (std::vector<double>{100.5, 20.25}));
  EXPECT_DOUBLE_EQ(s.total_filament_g, 0.36);
  EXPECT_DOUBLE_EQ(s.print_time_s, 3723);
}

TEST(PrusaSlicerRun, HangIsKilledAtTheTimeLimit) {
  TempDir dir;
  std::ofstream(dir.path / "m.3mf") << "x";
  SliceRequest r;
  r.executable = write_script(dir.path, "sleep 30");
  r.model_3mf = (dir.path / "m.3mf").string();
  r.profile_ini = kProfile;
  r.output_gcode = (dir.path / "out.gcode").string();
  r.timeout = 300ms;
  const SliceResult result = slice_with_prusa_slicer(r);
  EXPECT_EQ(result.outcome, SliceResult::kTimedOut) << result.message;
  EXPECT_LT(result.wall_s, 3.0);
  EXPECT_FALSE(fs::exists(r.output_gcode));
}

TEST(PrusaSlicerRun, FailuresAreOutcomesWithMessages) {
  TempDir dir;
  std::ofstream(dir.path / "m.3mf") << "x";
  SliceRequest r;
  r.model_3mf = (dir.path / "m.3mf").string();
  r.profile_ini = kProfile;
  r.output_gcode = (dir.path / "out.gcode").string();
  r.executable = write_script(dir.path, "exit 3");
  SliceResult result = slice_with_prusa_slicer(r);
  EXPECT_EQ(result.outcome, SliceResult::kFailed);
  EXPECT_EQ(result.exit_code, 3);
  r.executable = (dir.path / "no-such-slicer").string();
  EXPECT_EQ(slice_with_prusa_slicer(r).outcome, SliceResult::kNotStarted);
  // The address-space limit holds: a 2 GiB allocation under a 256 MiB cap fails.
  if (::access("/usr/bin/python3", X_OK) == 0) {
    r.executable = write_script(dir.path, "exec /usr/bin/python3 -c 'bytearray(2 << 30)'");
    r.address_space_bytes = 256u << 20;
    result = slice_with_prusa_slicer(r);
    EXPECT_EQ(result.outcome, SliceResult::kFailed) << result.message;
  }
  // Exits 0 but writes nothing.
  r.executable = write_script(dir.path, "exit 0");
  r.address_space_bytes = std::uint64_t(8) << 30;
  EXPECT_EQ(slice_with_prusa_slicer(r).outcome, SliceResult::kBadOutput);
  r.model_3mf = (dir.path / "missing.3mf").string();
  EXPECT_EQ(slice_with_prusa_slicer(r).outcome, SliceResult::kNotStarted);
}

// PrusaSlicer 2.5.0 now and then writes wipe tower moves to X-inf or X465367 (and a time
// estimate of days or INT_MIN seconds) for the same input that slices fine the next time.
TEST(PrusaSlicerRun, GarbageCoordinatesAreBadOutputAndSlicedAgain) {
  const GcodeStats bad = read_gcode_stats(
      "G1 X-inf Y169.300\nG1  X465367.188 Y0.260 F7800\nG0 X10 Y-5000\nG1 X10.5 Y20 E1\n"
      "G28 X0 Y0\nM104 S200\n; estimated printing time (normal mode) = 7d 3h 16m 42s\n");
  EXPECT_EQ(bad.bad_coordinates, 3);
  EXPECT_GT(bad.print_time_s, kMaxPlausiblePrintSeconds);
  TempDir dir;
  std::ofstream(dir.path / "m.3mf") << "x";
  SliceRequest r;
  r.model_3mf = (dir.path / "m.3mf").string();
  r.profile_ini = kProfile;
  r.output_gcode = (dir.path / "out.gcode").string();
  const std::string runs = (dir.path / "runs").string();
  // Garbage on the first run, a good G-code after.
  r.executable =
      write_script(dir.path,
                   "out=''; prev=''\nfor a in \"$@\"; do [ \"$prev\" = --output ] && out=\"$a\"; "
                   "prev=\"$a\"; done\necho run >> " +
                       runs +
                       "\n"
                       "if [ $(wc -l < " +
                       runs +
                       ") -eq 1 ]; then\n"
                       "  printf 'T0\\nG1 X-inf Y169.3\\nG1 X465367.188 Y0.26\\n"
                       "; estimated printing time (normal mode) = 7d 3h 16m 42s\\n' > \"$out\"\n"
                       "else\n  printf 'T0\\nG1 X10 Y10 E1\\n"
                       "; estimated printing time (normal mode) = 1h 2m 3s\\n' > \"$out\"\nfi");
  r.attempts = 1;
  SliceResult result = slice_with_prusa_slicer(r);
  EXPECT_EQ(result.outcome, SliceResult::kBadOutput);
  EXPECT_NE(result.message.find("2 non-finite or out-of-range coordinates"), std::string::npos)
      << result.message;
  EXPECT_FALSE(fs::exists(r.output_gcode));  // never renamed into place
  fs::remove(runs);
  r.attempts = 2;
  result = slice_with_prusa_slicer(r);
  EXPECT_EQ(result.outcome, SliceResult::kSliced) << result.message;
  EXPECT_DOUBLE_EQ(result.stats.print_time_s, 3723);
  EXPECT_EQ(result.stats.bad_coordinates, 0);
  std::ifstream in(runs);
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'),
            2);
}

TEST(PrusaSlicerRoundTrip, SlicesThePaintedToyWithThePaintedFilaments) {
  if (!have_prusa_slicer()) GTEST_SKIP() << "prusa-slicer not installed";
  TempDir dir;
  const PaintedToy toy = paint_toy(20, 20);
  ASSERT_EQ(toy.filaments_used, (std::set<int>{0, 1, 2, 3}));
  const std::string model = (dir.path / "toy.3mf").string();
  ASSERT_EQ(write_mmu_3mf(model, toy.print_mesh, toy.painting.face_code), "");
  SliceRequest r;
  r.executable = "/usr/bin/prusa-slicer";
  r.model_3mf = model;
  r.profile_ini = kProfile;
  r.output_gcode = (dir.path / "toy.gcode").string();
  r.log_path = (dir.path / "slicer.log").string();
  r.timeout = 300s;
  const SliceResult result = slice_with_prusa_slicer(r);
  ASSERT_EQ(result.outcome, SliceResult::kSliced) << result.message;
  // Red, blue, green and yellow are painted; white (T4) is loaded but never selected.
  EXPECT_EQ(result.stats.tools_used, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_GT(result.stats.tool_changes, 10);
  EXPECT_GT(result.stats.print_time_s, 60);
  EXPECT_LT(result.stats.print_time_s, kMaxPlausiblePrintSeconds);
  EXPECT_EQ(result.stats.bad_coordinates, 0);
  EXPECT_GE(result.stats.filament_g.size(), 4u);
  EXPECT_GT(result.stats.total_filament_g, 0);
  std::printf("toy: %d tool changes, %.0f s, %.2f g, %ld lines, sliced in %.1f s\n",
              result.stats.tool_changes, result.stats.print_time_s, result.stats.total_filament_g,
              result.stats.command_lines, result.wall_s);

  // The sliced job streams to the simulated printer: every command once, in order.
  std::ifstream in(r.output_gcode);
  std::stringstream text;
  text << in.rdbuf();
  const printer::GcodeProgram program = printer::parse_gcode(text.str());
  printer::MarlinSimulatorOptions sim_options;
  sim_options.command_time = 0us;
  sim_options.resend_rate = 0.002;
  printer::MarlinSimulator sim(sim_options);
  auto fake = std::make_shared<printer::FakePrinter>("127.0.0.1", sim.port());
  printer::FakeUsbBackend backend;
  backend.add_printer(fake);
  auto device = backend.open(backend.enumerate().at(0)).value();
  ASSERT_TRUE(device);
  printer::MarlinStreamer streamer;
  const printer::StreamProgress p = streamer.run(*device, program);
  EXPECT_EQ(p.state, printer::StreamState::kDone) << p.message;
  EXPECT_GT(p.resends, 0);
  EXPECT_TRUE(sim.executed() == program.commands);
  EXPECT_EQ(program.tool_changes, result.stats.tool_changes);
}

TEST(PrusaSlicerRoundTrip, SplitFacePaintsTheRightQuarter) {
  if (!have_prusa_slicer()) GTEST_SKIP() << "prusa-slicer not installed";
  TempDir dir;
  // A 20 mm cube at (100..120, 100..120); bottom triangle 0 is (v0, v1, v2) =
  // ((100,100), (120,120), (120,100)). Its child 0 (the v0 quarter) is extruder 2.
  TriMesh cube;
  cube.V.resize(8, 3);
  cube.V << 100, 100, 0, 120, 100, 0, 120, 120, 0, 100, 120, 0, 100, 100, 20, 120, 100, 20, 120,
      120, 20, 100, 120, 20;
  cube.F.resize(12, 3);
  cube.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7,
      6, 3, 0, 4, 3, 4, 7;
  std::vector<std::string> codes(12, mmu_leaf_code(1));
  codes[0] = "84443";
  const std::string model = (dir.path / "cube.3mf").string();
  ASSERT_EQ(write_mmu_3mf(model, cube, codes), "");
  SliceRequest r;
  r.executable = "/usr/bin/prusa-slicer";
  r.model_3mf = model;
  r.profile_ini = kProfile;
  r.output_gcode = (dir.path / "cube.gcode").string();
  const SliceResult result = slice_with_prusa_slicer(r);
  ASSERT_EQ(result.outcome, SliceResult::kSliced) << result.message;
  EXPECT_EQ(result.stats.tools_used, (std::vector<int>{0, 1}));
  // Every extrusion with T1 in the bottom layers near the cube lies in the v0 quarter.
  std::ifstream in(r.output_gcode);
  std::string line;
  int tool = -1, inside = 0, outside = 0;
  double x = 0, y = 0, z = 0;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find(';'));
    if (line.size() > 1 && line[0] == 'T' && std::isdigit(static_cast<unsigned char>(line[1]))) {
      tool = std::atoi(line.c_str() + 1);
      continue;
    }
    if (line.rfind("G1 ", 0) != 0) continue;
    double e = 0;
    std::istringstream words(line.substr(3));
    std::string w;
    while (words >> w) {
      const double v = std::atof(w.c_str() + 1);
      if (w[0] == 'X') x = v;
      if (w[0] == 'Y') y = v;
      if (w[0] == 'Z') z = v;
      if (w[0] == 'E') e = v;
    }
    if (tool != 1 || e <= 0 || z > 1.0 || x < 95 || x > 125 || y < 95 || y > 125) continue;
    if (x <= 111 && y <= x + 1 && y >= 99)
      ++inside;
    else
      ++outside;
  }
  EXPECT_GT(inside, 20);
  EXPECT_EQ(outside, 0);
}
