#include "pipeline/export/write_glb.h"

#include "pipeline/export/textured_mesh_checks.h"
#include "pipeline/io/atomic_file.h"

#include <draco/core/encoder_buffer.h>
#include <draco/io/gltf_encoder.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cs {

Eigen::MatrixX3d glb_positions(const Eigen::MatrixX3d& P) {
  Eigen::MatrixX3d G(P.rows(), 3);
  if (P.rows() == 0) return G;
  const Eigen::RowVector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  G.col(0) = (P.col(0).array() - 0.5 * (lo.x() + hi.x())) / 1000.0;
  G.col(1) = (P.col(2).array() - lo.z()) / 1000.0;
  G.col(2) = -(P.col(1).array() - 0.5 * (lo.y() + hi.y())) / 1000.0;
  return G;
}

PipelineExpected<void> write_glb(const TexturedMesh& mesh, const WriteGlbOptions& options,
                                 const std::filesystem::path& path) {
  const std::string name = path.string();
  if (std::string err = check_textured_mesh(mesh, name); !err.empty())
    return pipeline_error(PipelineErrc::kInvalidInput, std::move(err));
  if (options.position_bits < 1 || options.position_bits > 30 || options.tex_coord_bits < 1 ||
      options.tex_coord_bits > 30 || options.compression_level < 0 ||
      options.compression_level > 10)
    return pipeline_error(PipelineErrc::kInvalidInput,
                          name + ": Draco quantisation bits must be 1..30 and the level 0..10");
  if (!mesh.mesh.V.allFinite())
    return pipeline_error(PipelineErrc::kInvalidInput,
                          name + ": the toy has non-finite vertex coordinates");
  const Eigen::MatrixX3d G = glb_positions(mesh.mesh.V);

  const int num_faces = mesh.num_faces();
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(num_faces);
  builder.SetName(options.name);
  const int pos_att =
      builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DataType::DT_FLOAT32);
  const int uv_att =
      builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DataType::DT_FLOAT32);
  for (int f = 0; f < num_faces; ++f) {
    std::array<std::array<float, 3>, 3> p;
    std::array<std::array<float, 2>, 3> t;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.mesh.F(f, k);
      const int tv = mesh.face_uv(f, k);
      for (int d = 0; d < 3; ++d) p[k][d] = static_cast<float>(G(v, d));
      // Draco's glTF encoder flips v on the way out (its meshes keep OBJ's v up), so the
      // TexturedMesh convention goes in as is.
      t[k] = {static_cast<float>(mesh.uv(tv, 0)), static_cast<float>(mesh.uv(tv, 1))};
    }
    const draco::FaceIndex fi(static_cast<uint32_t>(f));
    builder.SetAttributeValuesForFace(pos_att, fi, p[0].data(), p[1].data(), p[2].data());
    builder.SetAttributeValuesForFace(uv_att, fi, t[0].data(), t[1].data(), t[2].data());
  }
  std::unique_ptr<draco::Mesh> dmesh = builder.Finalize();
  if (dmesh == nullptr)
    return pipeline_error(PipelineErrc::kFormat, name + ": Draco could not build the mesh");

  auto texture = std::make_unique<draco::Texture>();
  try {
    if (!cv::imencode(".png", mesh.texture, texture->source_image().MutableEncodedData()))
      return pipeline_error(PipelineErrc::kFormat, name + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return pipeline_error(PipelineErrc::kFormat, name + ": PNG encoding failed: " + e.what());
  }
  texture->source_image().set_mime_type("image/png");
  draco::Material* material = dmesh->GetMaterialLibrary().MutableMaterial(0);
  material->SetName(options.name);
  material->SetMetallicFactor(0.0f);  // a painted toy, not metal
  material->SetRoughnessFactor(1.0f);
  material->SetTextureMap(std::move(texture), draco::TextureMap::COLOR, 0);

  draco::DracoCompressionOptions compression;
  compression.compression_level = options.compression_level;
  compression.quantization_position.SetQuantizationBits(options.position_bits);
  compression.quantization_bits_tex_coord = options.tex_coord_bits;
  dmesh->SetCompressionEnabled(true);
  dmesh->SetCompressionOptions(compression);

  draco::GltfEncoder encoder;
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeToBuffer(*dmesh, &buffer);
  if (!status.ok())
    return pipeline_error(PipelineErrc::kFormat,
                          name + ": Draco glTF encoding failed: " + status.error_msg_string());
  return write_file_atomically(path, std::string_view(buffer.data(), buffer.size()));
}

}  // namespace cs
