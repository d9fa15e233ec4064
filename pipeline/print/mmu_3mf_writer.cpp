#include "pipeline/print/mmu_3mf_writer.h"

#include <zip.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "pipeline/io/atomic_file.h"

namespace cs {
namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const char* kContentTypes =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n"
    " <Default Extension=\"rels\" "
    "ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n"
    " <Default Extension=\"model\" "
    "ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n"
    "</Types>\n";

const char* kRels =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
    " <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel-1\" "
    "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n"
    "</Relationships>\n";

std::string model_xml(const TriMesh& mesh, const std::vector<std::string>& codes,
                      const std::string& name) {
  std::ostringstream x;
  x.precision(9);
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<model unit=\"millimeter\" xml:lang=\"en-US\" "
       "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\" "
       "xmlns:slic3rpe=\"http://schemas.slic3r.org/3mf/2017/06\">\n"
       " <metadata name=\"slic3rpe:Version3mf\">1</metadata>\n"
       " <metadata name=\"slic3rpe:MmPaintingVersion\">1</metadata>\n"
       " <metadata name=\"Application\">CreatureShop</metadata>\n"
       " <metadata name=\"Title\">"
    << xml_escape(name)
    << "</metadata>\n"
       " <resources>\n"
       "  <object id=\"1\" type=\"model\">\n"
       "   <mesh>\n"
       "    <vertices>\n";
  for (int v = 0; v < mesh.V.rows(); ++v)
    x << "     <vertex x=\"" << mesh.V(v, 0) << "\" y=\"" << mesh.V(v, 1) << "\" z=\""
      << mesh.V(v, 2) << "\"/>\n";
  x << "    </vertices>\n    <triangles>\n";
  for (int f = 0; f < mesh.F.rows(); ++f) {
    x << "     <triangle v1=\"" << mesh.F(f, 0) << "\" v2=\"" << mesh.F(f, 1) << "\" v3=\""
      << mesh.F(f, 2) << "\"";
    if (!codes[f].empty()) x << " slic3rpe:mmu_segmentation=\"" << codes[f] << "\"";
    x << "/>\n";
  }
  x << "    </triangles>\n   </mesh>\n  </object>\n </resources>\n"
       " <build>\n  <item objectid=\"1\"/>\n </build>\n</model>\n";
  return x.str();
}

bool add_entry(zip_t* zip, const char* name, const std::string& content, std::string* error) {
  // libzip reads the buffer at zip_close: keep a copy it owns.
  void* copy = std::malloc(content.size() ? content.size() : 1);
  if (!copy) {
    *error = "out of memory";
    return false;
  }
  std::memcpy(copy, content.data(), content.size());
  zip_source_t* source = zip_source_buffer(zip, copy, content.size(), 1);
  if (!source) {
    std::free(copy);
    *error = std::string("zip source: ") + zip_strerror(zip);
    return false;
  }
  if (zip_file_add(zip, name, source, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) < 0) {
    zip_source_free(source);
    *error = std::string("zip add ") + name + ": " + zip_strerror(zip);
    return false;
  }
  return true;
}

}  // namespace

std::string write_mmu_3mf(const std::string& path, const TriMesh& mesh_mm,
                          const std::vector<std::string>& face_codes,
                          const std::string& object_name) {
  if (mesh_mm.F.rows() == 0 || static_cast<long>(face_codes.size()) != mesh_mm.F.rows())
    return "write_mmu_3mf: need one code per face of a non-empty mesh";
  if (mesh_mm.F.minCoeff() < 0 || mesh_mm.F.maxCoeff() >= mesh_mm.V.rows())
    return "write_mmu_3mf: face indices out of range";
  for (const std::string& c : face_codes)
    if (c.find_first_not_of("0123456789ABCDEF") != std::string::npos)
      return "write_mmu_3mf: a face code is not upper-case hex";

  const std::filesystem::path target(path);
  const std::filesystem::path temporary = temporary_path_for(target);
  int zerr = 0;
  zip_t* zip = zip_open(temporary.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &zerr);
  if (!zip) {
    zip_error_t e;
    zip_error_init_with_code(&e, zerr);
    std::string msg = "cannot create " + temporary.string() + ": " + zip_error_strerror(&e);
    zip_error_fini(&e);
    return msg;
  }
  std::string error;
  const bool ok =
      add_entry(zip, "[Content_Types].xml", kContentTypes, &error) &&
      add_entry(zip, "_rels/.rels", kRels, &error) &&
      add_entry(zip, "3D/3dmodel.model", model_xml(mesh_mm, face_codes, object_name), &error);
  if (!ok) {
    zip_discard(zip);
    std::filesystem::remove(temporary);
    return error;
  }
  if (zip_close(zip) != 0) {
    error = std::string("cannot write ") + temporary.string() + ": " + zip_strerror(zip);
    zip_discard(zip);
    std::filesystem::remove(temporary);
    return error;
  }
  if (const auto committed = commit_temporary(temporary, target); !committed)
    return committed.error().message;
  return {};
}

}  // namespace cs
