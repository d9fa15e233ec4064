// creatureshop-filament-preview: the filament preview of a painted build, in a fresh process.
//
// The paint child of the pipeline worker (pipeline_worker.cpp) is a fork of the kiosk daemon,
// whose touch UI holds an EGL display and context on its render thread: a forked child that
// touches EGL then waits forever on the parent's driver state (llvmpipe's rasteriser threads do
// not survive a fork; tested in FilamentWorker.ThePreviewRendersWhileTheParent...). So the
// paint child execs this program, which starts EGL from nothing.
//
// In:  stdin, one JSON object: {"out_dir": build folder with the printable toy
//      creature_print.obj and creature_print_texture.png (the mesh that was painted, printer
//      millimetres, z up; shown upright in the view frame of cs::print_to_view_frame), "panel_px":
//      N, "filaments": [{"name", "srgb": "rrggbb", "area_mm2"}] (all loaded, T0 first), "codes":
//      [one slic3rpe:mmu_segmentation per face]}.
// Out: out_dir/filament_preview.json, then out_dir/filament_preview.png, each atomically;
//      exit 0. Otherwise exit 1 and a last line "filament preview not rendered: why".
//      stdout is paint.log.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/export/print_transform.h"
#include "pipeline/export/write_textured_obj.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/print/filament_preview.h"
#include "render/gles_mesh_renderer.h"

namespace {

std::string hex_srgb(const std::array<std::uint8_t, 3>& c) {
  char s[8];
  std::snprintf(s, sizeof s, "%02x%02x%02x", c[0], c[1], c[2]);
  return s;
}

bool parse_hex(const std::string& s, std::array<std::uint8_t, 3>* c) {
  if (s.size() != 6 || s.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    return false;
  for (int i = 0; i < 3; ++i)
    (*c)[i] = static_cast<std::uint8_t>(std::stoul(s.substr(2 * i, 2), nullptr, 16));
  return true;
}

// Peak address space and resident size of this process (/proc/self/status), for paint.log.
std::string memory_peaks() {
  std::ifstream in("/proc/self/status");
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("VmPeak:", 0) == 0 || line.rfind("VmHWM:", 0) == 0) {
      std::istringstream fields(line);
      std::string key;
      long kib = 0;
      fields >> key >> kib;
      out += (out.empty() ? "" : ", ") + key.substr(0, key.size() - 1) + " " +
             std::to_string(kib / 1024) + " MiB";
    }
  }
  return out;
}

std::string render(const nlohmann::json& in) {
  const auto start = std::chrono::steady_clock::now();
  if (!in.is_object() || !in.contains("out_dir") || !in["out_dir"].is_string() ||
      !in.contains("filaments") || !in["filaments"].is_array() || !in.contains("codes") ||
      !in["codes"].is_array())
    return "malformed request";
  const std::string out_dir = in["out_dir"].get<std::string>();
  std::vector<cs::Filament> filaments;
  std::vector<double> area;
  for (const nlohmann::json& f : in["filaments"]) {
    cs::Filament filament;
    if (!f.is_object() || !f.contains("srgb") || !f["srgb"].is_string() ||
        !parse_hex(f["srgb"].get<std::string>(), &filament.srgb))
      return "malformed filament";
    filament.name = f.value("name", "");
    filaments.push_back(filament);
    area.push_back(f.contains("area_mm2") && f["area_mm2"].is_number() ? f["area_mm2"].get<double>()
                                                                       : 0.0);
  }
  cs::MmuPainting painting;
  for (const nlohmann::json& c : in["codes"]) {
    if (!c.is_string()) return "malformed painting code";
    painting.face_code.push_back(c.get<std::string>());
  }
  cs::PipelineExpected<cs::TexturedMesh> obj =
      cs::read_textured_obj(out_dir + "/creature_print.obj");
  if (!obj) return "cannot read creature_print.obj: " + obj.error().message;
  if (obj->texture.empty()) return "cannot read creature_print_texture.png";
  cs::TexturedMesh& mesh = *obj;
  // The same faces in the same order (the painting's codes are per face), turned to stand up.
  mesh.mesh.V = cs::print_to_view_frame(mesh.mesh.V);

  auto created = cs::render::make_gles_mesh_renderer();
  if (!created) return "no EGL renderer: " + created.error().message;
  std::unique_ptr<cs::MeshRenderer> renderer = std::move(*created);
  cs::FilamentPreviewOptions options;
  options.panel_px = in.value("panel_px", options.panel_px);
  options.background = cs::filament_preview_background(filaments);
  const std::array<std::uint8_t, 3> background = {static_cast<std::uint8_t>(options.background[2]),
                                                  static_cast<std::uint8_t>(options.background[1]),
                                                  static_cast<std::uint8_t>(options.background[0])};
  const cs::PipelineExpected<cs::FilamentPreviewImage> preview =
      cs::render_filament_preview(*renderer, mesh, painting, filaments, options);
  if (!preview) return preview.error().message;
  // EGL goes before anything is written: a driver that crashes on the way out then leaves no
  // files, never a preview that the worker reports as not rendered.
  const std::string backend(renderer->backend());
  renderer.reset();

  double total = 0;
  for (double a : area) total += a;
  nlohmann::json used = nlohmann::json::array();
  for (std::size_t k = 0; k < filaments.size(); ++k) {
    if (area[k] <= 0) continue;
    used.push_back({{"tool", k},
                    {"name", filaments[k].name},
                    {"srgb", hex_srgb(filaments[k].srgb)},
                    {"area_share", total > 0 ? area[k] / total : 0.0}});
  }
  const nlohmann::json info = {{"format", "creatureshop.filament_preview"},
                               {"version", 1},
                               {"image", "filament_preview.png"},
                               {"width", preview->image.cols},
                               {"height", preview->image.rows},
                               {"panel_px", options.panel_px},
                               {"panel_top", preview->panel_top},
                               {"background", hex_srgb(background)},
                               {"filaments", used}};
  if (const auto json =
          cs::write_file_atomically(out_dir + "/filament_preview.json", info.dump(2) + "\n");
      !json)
    return json.error().message;
  std::vector<uchar> png;
  if (!cv::imencode(".png", preview->image, png)) return "cannot encode the PNG";
  if (const auto image = cs::write_file_atomically(
          out_dir + "/filament_preview.png",
          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      !image)
    return image.error().message;
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("filament preview: %d x %d, %zu of %zu filaments, %.0f ms (%s)\n",
              preview->image.cols, preview->image.rows, used.size(), filaments.size(), ms,
              backend.c_str());
  return {};
}

}  // namespace

int main() {
  std::string error;
  try {
    const std::string text{std::istreambuf_iterator<char>(std::cin),
                           std::istreambuf_iterator<char>()};
    error = render(nlohmann::json::parse(text, nullptr, false));
  } catch (const std::bad_alloc&) {
    error = "out of memory (address space limit)";
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::printf("preview process: %s\n", memory_peaks().c_str());
  if (!error.empty()) std::printf("filament preview not rendered: %s\n", error.c_str());
  std::fflush(stdout);
  return error.empty() ? 0 : 1;
}
