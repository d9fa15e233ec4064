#include "pipeline/io/obj_io.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace cs {

std::string obj_text(const std::vector<NamedMesh>& objects) {
  std::string out =
      "# CreatureShop Kiosk: drawing frame, X right, Y up, Z toward the viewer, pixels\n";
  char line[128];
  int base = 1;
  for (const auto& obj : objects) {
    out += "o " + obj.name + "\n";
    for (Eigen::Index v = 0; v < obj.mesh.V.rows(); ++v) {
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", obj.mesh.V(v, 0), obj.mesh.V(v, 1),
                    obj.mesh.V(v, 2));
      out += line;
    }
    for (Eigen::Index f = 0; f < obj.mesh.F.rows(); ++f) {
      std::snprintf(line, sizeof line, "f %d %d %d\n", obj.mesh.F(f, 0) + base,
                    obj.mesh.F(f, 1) + base, obj.mesh.F(f, 2) + base);
      out += line;
    }
    base += static_cast<int>(obj.mesh.V.rows());
  }
  return out;
}

ObjReadResult read_obj(const std::filesystem::path& file) {
  ObjReadResult r;
  std::ifstream in(file);
  if (!in) {
    r.error = file.string() + ": cannot open";
    return r;
  }
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> faces;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      if (!(ss >> p.x() >> p.y() >> p.z())) {
        r.error = file.string() + ":" + std::to_string(line_no) + ": bad vertex";
        return r;
      }
      verts.push_back(p);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ss >> tok) {
        int value = 0;
        const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), value);
        if (res.ec != std::errc()) {
          r.error = file.string() + ":" + std::to_string(line_no) + ": bad face index";
          return r;
        }
        value = value < 0 ? static_cast<int>(verts.size()) + value : value - 1;
        if (value < 0 || value >= static_cast<int>(verts.size())) {
          r.error = file.string() + ":" + std::to_string(line_no) + ": face index out of range";
          return r;
        }
        idx.push_back(value);
      }
      for (size_t k = 2; k < idx.size(); ++k) faces.emplace_back(idx[0], idx[k - 1], idx[k]);
    } else if (tag == "o") {
      ++r.objects;
    }
  }
  r.mesh.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) r.mesh.V.row(static_cast<Eigen::Index>(i)) = verts[i];
  r.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) r.mesh.F.row(static_cast<Eigen::Index>(i)) = faces[i];
  return r;
}

}  // namespace cs
