#include "firmware_host/print_fit.h"

#include "pipeline/export/lib3mf_handle.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace cs::kiosk {

namespace {

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
}  // namespace

std::optional<ModelExtent> read_model_extent(const std::string& model_3mf, std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<ModelExtent> {
    if (error) *error = model_3mf + ": " + what;
    return std::nullopt;
  };
  try {
    Lib3mfHandle model, reader, meshes;
    if (NMR::lib3mf_createmodel(model.out()) != 0) return fail("lib3mf cannot create a model");
    if (NMR::lib3mf_model_queryreader(model.get(), "3mf", reader.out()) != 0)
      return fail("lib3mf has no 3mf reader");
    if (NMR::lib3mf_reader_readfromfileutf8(reader.get(), model_3mf.c_str()) != 0)
      return fail("not a readable 3MF file");
    DWORD unit = 0;
    if (NMR::lib3mf_model_getunit(model.get(), &unit) != 0 || unit != NMR::MODELUNIT_MILLIMETER)
      return fail("the model is not in millimetres");
    if (NMR::lib3mf_model_getmeshobjects(model.get(), meshes.out()) != 0)
      return fail("no mesh objects");
    std::array<double, 3> lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    BOOL has = false;
    std::size_t count = 0;
    while (NMR::lib3mf_resourceiterator_movenext(meshes.get(), &has) == 0 && has) {
      Lib3mfHandle mesh;
      if (NMR::lib3mf_resourceiterator_getcurrent(meshes.get(), mesh.out()) != 0) continue;
      DWORD nv = 0;
      if (NMR::lib3mf_meshobject_getvertexcount(mesh.get(), &nv) != 0 || nv == 0) continue;
      std::vector<NMR::MODELMESHVERTEX> vertices(nv);
      if (NMR::lib3mf_meshobject_getvertices(mesh.get(), vertices.data(), nv, nullptr) != 0)
        continue;
      for (const auto& v : vertices)
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], static_cast<double>(v.m_fPosition[k]));
          hi[k] = std::max(hi[k], static_cast<double>(v.m_fPosition[k]));
        }
      count += nv;
    }
    if (count == 0) return fail("the model has no vertices");
    ModelExtent e;
    for (int k = 0; k < 3; ++k) e.size_mm[k] = hi[k] - lo[k];
    return e;
  } catch (...) {
    return fail("lib3mf failed");
  }
}

PrintFit fit_print_height(const ModelExtent& extent, double requested_height_mm,
                          const std::array<double, 3>& volume_mm, double min_height_mm) {
  PrintFit fit;
  double factor = 1.0;
  const bool known = volume_mm[0] > 0 && volume_mm[1] > 0 && volume_mm[2] > 0;
  if (known)
    for (int k = 0; k < 3; ++k)
      if (extent.size_mm[k] > 0) factor = std::min(factor, volume_mm[k] / extent.size_mm[k]);
  fit.height_mm = requested_height_mm;
  if (factor < 1.0) {
    fit.height_mm = std::floor(requested_height_mm * factor * 10.0) / 10.0;
    fit.scaled = true;
  }
  const std::string size = mm(extent.size_mm[0]) + " x " + mm(extent.size_mm[1]) + " x " +
                           mm(extent.size_mm[2]) + " mm at " + mm(requested_height_mm) + " mm";
  const std::string volume =
      mm(volume_mm[0]) + " x " + mm(volume_mm[1]) + " x " + mm(volume_mm[2]) + " mm";
  if (fit.height_mm < min_height_mm) {
    fit.staff_reason = "model " + size + " fits the build volume " + volume + " only at " +
                       mm(fit.height_mm) + " mm, below print.min_height_mm " + mm(min_height_mm);
    return fit;
  }
  fit.fits = true;
  return fit;
}

}  // namespace cs::kiosk
