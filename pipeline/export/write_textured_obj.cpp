#include "pipeline/export/write_textured_obj.h"

#include "pipeline/export/textured_mesh_checks.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/io/obj_io.h"

#include <opencv2/imgcodecs.hpp>

#include <string>
#include <utility>
#include <vector>

namespace cs {

PipelineExpected<void> write_textured_obj(const TexturedMesh& mesh,
                                          const WriteTexturedObjOptions& options,
                                          const std::filesystem::path& obj_path) {
  if (std::string err = check_textured_mesh(mesh, obj_path.string()); !err.empty())
    return pipeline_error(PipelineErrc::kInvalidInput, std::move(err));
  if (options.material.empty() || options.material.find_first_of(" \t\r\n") != std::string::npos)
    return pipeline_error(PipelineErrc::kInvalidInput,
                          obj_path.string() + ": the material name must be one word");
  const std::string stem = obj_path.stem().string();
  const std::string mtl_name = stem + ".mtl";
  const std::string png_name = stem + "_texture.png";
  const std::filesystem::path dir = obj_path.parent_path();

  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", mesh.texture, png))
      return pipeline_error(PipelineErrc::kFormat,
                            (dir / png_name).string() + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return pipeline_error(PipelineErrc::kFormat,
                          (dir / png_name).string() + ": PNG encoding failed: " + e.what());
  }
  if (auto written = write_file_atomically(
          dir / png_name, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      !written)
    return written;

  const std::string mtl = "# CreatureShop Kiosk\nnewmtl " + options.material +
                          "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd " + png_name + "\n";
  // A failure after the PNG is written takes the companions away again: no set of files that
  // looks complete is left without its OBJ.
  const auto remove_companions = [&](PipelineExpected<void> failed) {
    std::error_code ignore;
    std::filesystem::remove(dir / png_name, ignore);
    std::filesystem::remove(dir / mtl_name, ignore);
    return failed;
  };
  if (auto written = write_file_atomically(dir / mtl_name, mtl); !written)
    return remove_companions(std::move(written));

  Eigen::MatrixX3d normals;
  if (options.normals) {
    Eigen::VectorXd areas;
    vertex_normals_and_areas(mesh.mesh.V, mesh.mesh.F, normals, areas);
  }
  if (auto written = write_file_atomically(
          obj_path, textured_obj_text(stem, mesh.mesh, mesh.uv, mesh.face_uv, mtl_name,
                                      options.material, options.normals ? &normals : nullptr));
      !written)
    return remove_companions(std::move(written));
  return {};
}

PipelineExpected<TexturedMesh> read_textured_obj(const std::filesystem::path& obj_path) {
  const PipelineExpected<ObjMesh> read = read_obj(obj_path);
  if (!read) return cs::Unexpected(read.error());
  const ObjMesh& obj = *read;
  if (obj.mesh.F.rows() == 0) {
    return pipeline_error(PipelineErrc::kFormat, obj_path.filename().string() + " has no faces");
  }
  TexturedMesh out;
  out.mesh = obj.mesh;
  if (obj.face_uv.rows() != obj.mesh.F.rows()) return out;
  const std::filesystem::path png =
      obj_path.parent_path() / (obj_path.stem().string() + "_texture.png");
  cv::Mat texture = cv::imread(png.string(), cv::IMREAD_COLOR);
  if (texture.empty()) return out;
  out.uv = obj.uv;
  out.face_uv = obj.face_uv;
  out.texture = texture;
  return out;
}

}  // namespace cs
