#include "pipeline/io/obj_io.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace cs {
namespace {

// Shortest round-trip digits: the file holds exactly the mesh that was checked. Rounding to a
// fixed number of decimals can push apart faces that the union left a hair apart into each other.
void append_vertices(const Eigen::MatrixX3d& V, std::string& out) {
  char line[128];
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    char* p = line;
    *p++ = 'v';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = std::to_chars(p, line + sizeof line, V(v, k) + 0.0).ptr;  // + 0.0: no "-0"
    }
    *p++ = '\n';
    out.append(line, p);
  }
}

constexpr const char* kFrameComment =
    "# CreatureShop Kiosk: drawing frame, X right, Y up, Z toward the viewer, pixels\n";

// Parses one 1-based (or negative, relative) OBJ index; -1 when malformed or out of range.
int parse_index(std::string_view text, int count) {
  int value = 0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), value);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size()) return -1;
  value = value < 0 ? count + value : value - 1;
  return value >= 0 && value < count ? value : -1;
}

}  // namespace

std::string obj_text(const std::vector<NamedMesh>& objects) {
  std::string out = kFrameComment;
  char line[128];
  int base = 1;
  for (const auto& obj : objects) {
    out += "o " + obj.name + "\n";
    append_vertices(obj.mesh.V, out);
    for (Eigen::Index f = 0; f < obj.mesh.F.rows(); ++f) {
      std::snprintf(line, sizeof line, "f %d %d %d\n", obj.mesh.F(f, 0) + base,
                    obj.mesh.F(f, 1) + base, obj.mesh.F(f, 2) + base);
      out += line;
    }
    base += static_cast<int>(obj.mesh.V.rows());
  }
  return out;
}

std::string textured_obj_text(const std::string& name, const TriMesh& mesh,
                              const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& face_uv,
                              const std::string& mtllib, const std::string& material,
                              const Eigen::MatrixX3d* normals) {
  std::string out = kFrameComment;
  out += "mtllib " + mtllib + "\n";
  out += "o " + name + "\n";
  append_vertices(mesh.V, out);
  char line[160];
  for (Eigen::Index t = 0; t < uv.rows(); ++t) {
    std::snprintf(line, sizeof line, "vt %.7f %.7f\n", uv(t, 0), uv(t, 1));
    out += line;
  }
  if (normals != nullptr) {
    for (Eigen::Index v = 0; v < normals->rows(); ++v) {
      std::snprintf(line, sizeof line, "vn %.5f %.5f %.5f\n", (*normals)(v, 0), (*normals)(v, 1),
                    (*normals)(v, 2));
      out += line;
    }
  }
  out += "usemtl " + material + "\n";
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int a = mesh.F(f, 0) + 1, b = mesh.F(f, 1) + 1, c = mesh.F(f, 2) + 1;
    const int ta = face_uv(f, 0) + 1, tb = face_uv(f, 1) + 1, tc = face_uv(f, 2) + 1;
    if (normals != nullptr) {
      std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d\n", a, ta, a, b, tb, b, c, tc,
                    c);
    } else {
      std::snprintf(line, sizeof line, "f %d/%d %d/%d %d/%d\n", a, ta, b, tb, c, tc);
    }
    out += line;
  }
  return out;
}

PipelineExpected<ObjMesh> read_obj(const std::filesystem::path& file) {
  ObjMesh r;
  std::ifstream in(file);
  if (!in) return pipeline_error(PipelineErrc::kIo, file.string() + ": cannot open");
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector2d> tex;
  std::vector<Eigen::Vector3i> faces;
  std::vector<Eigen::Vector3i> face_tex;
  bool every_corner_has_vt = true;
  std::string line;
  int line_no = 0;
  const auto fail = [&](const char* what) {
    return pipeline_error(PipelineErrc::kFormat,
                          file.string() + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      if (!(ss >> p.x() >> p.y() >> p.z())) return fail("bad vertex");
      verts.push_back(p);
    } else if (tag == "vt") {
      Eigen::Vector2d t;
      if (!(ss >> t.x() >> t.y())) return fail("bad texture coordinate");
      tex.push_back(t);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::vector<int> tidx;
      std::string tok;
      while (ss >> tok) {
        const std::string_view corner(tok);
        const size_t slash = corner.find('/');
        const int value = parse_index(corner.substr(0, slash), static_cast<int>(verts.size()));
        if (value < 0) {
          int ignored = 0;
          const auto head = corner.substr(0, slash);
          const bool numeric =
              std::from_chars(head.data(), head.data() + head.size(), ignored).ec == std::errc();
          return fail(numeric ? "face index out of range" : "bad face index");
        }
        idx.push_back(value);
        int t = -1;
        if (slash != std::string_view::npos) {
          const std::string_view rest = corner.substr(slash + 1);
          const std::string_view vt = rest.substr(0, rest.find('/'));
          if (!vt.empty()) {
            t = parse_index(vt, static_cast<int>(tex.size()));
            if (t < 0) return fail("texture coordinate index out of range");
          }
        }
        if (t < 0) every_corner_has_vt = false;
        tidx.push_back(t);
      }
      for (size_t k = 2; k < idx.size(); ++k) {
        faces.emplace_back(idx[0], idx[k - 1], idx[k]);
        face_tex.emplace_back(tidx[0], tidx[k - 1], tidx[k]);
      }
    } else if (tag == "o") {
      ++r.objects;
    } else if (tag == "mtllib" && r.mtllib.empty()) {
      ss >> r.mtllib;
    }
  }
  r.mesh.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) r.mesh.V.row(static_cast<Eigen::Index>(i)) = verts[i];
  r.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) r.mesh.F.row(static_cast<Eigen::Index>(i)) = faces[i];
  r.uv.resize(static_cast<Eigen::Index>(tex.size()), 2);
  for (size_t i = 0; i < tex.size(); ++i) r.uv.row(static_cast<Eigen::Index>(i)) = tex[i];
  if (every_corner_has_vt && !faces.empty()) {
    r.face_uv.resize(static_cast<Eigen::Index>(face_tex.size()), 3);
    for (size_t i = 0; i < face_tex.size(); ++i)
      r.face_uv.row(static_cast<Eigen::Index>(i)) = face_tex[i];
  }
  return r;
}

}  // namespace cs
