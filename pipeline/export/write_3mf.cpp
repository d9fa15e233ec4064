#include "pipeline/export/write_3mf.h"

#include "pipeline/export/lib3mf_handle.h"
#include "pipeline/export/textured_mesh_checks.h"
#include "pipeline/io/atomic_file.h"

#include <Model/COM/NMR_DLLInterfaces.h>
#include <opencv2/imgcodecs.hpp>

#include <string>
#include <utility>
#include <vector>

namespace cs {
namespace {

constexpr const char* kTexturePath = "/3D/Textures/creature_texture.png";
constexpr const char* kTextureRelationship =
    "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture";

// "step: lib3mf message (code)" for a failed call on `instance`.
std::string lib3mf_error(const char* step, NMR::PLib3MFBase* instance, int result) {
  std::string message = std::string(step) + " failed (lib3mf " + std::to_string(result);
  if (instance != nullptr) {
    DWORD code = 0;
    LPCSTR text = nullptr;
    if (NMR::lib3mf_getlasterror(instance, &code, &text) == 0 && text != nullptr) {
      message += ", " + std::to_string(code) + ": " + text;
    }
  }
  return message + ")";
}

}  // namespace

PipelineExpected<void> write_3mf(const TexturedMesh& mesh, const Write3mfOptions& options,
                                 const std::filesystem::path& path) {
  const std::string name = path.string();
  if (std::string err = check_textured_mesh(mesh, name); !err.empty())
    return pipeline_error(PipelineErrc::kInvalidInput, std::move(err));
  if (!mesh.mesh.V.allFinite())
    return pipeline_error(PipelineErrc::kInvalidInput,
                          name + ": the toy has non-finite vertex coordinates");
  const Eigen::MatrixX3d& print_V = mesh.mesh.V;

  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", mesh.texture, png))
      return pipeline_error(PipelineErrc::kFormat, name + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return pipeline_error(PipelineErrc::kFormat, name + ": PNG encoding failed: " + e.what());
  }

  Lib3mfHandle model;
  int r = NMR::lib3mf_createmodel(model.out());
  if (r != 0)
    return pipeline_error(PipelineErrc::kFormat,
                          name + ": " + lib3mf_error("creating the model", nullptr, r));
  const auto fail = [&](const char* step, NMR::PLib3MFBase* on, int code,
                        PipelineErrc errc = PipelineErrc::kFormat) {
    return pipeline_error(errc, name + ": " + lib3mf_error(step, on, code));
  };
  if ((r = NMR::lib3mf_model_setunit(model.get(), NMR::MODELUNIT_MILLIMETER)) != 0)
    return fail("setting the unit", model.get(), r);

  Lib3mfHandle attachment;
  if ((r = NMR::lib3mf_model_addattachmentutf8(model.get(), const_cast<char*>(kTexturePath),
                                               const_cast<char*>(kTextureRelationship),
                                               attachment.out())) != 0)
    return fail("adding the texture attachment", model.get(), r);
  if ((r = NMR::lib3mf_attachment_readfrombuffer(attachment.get(), png.data(), png.size())) != 0)
    return fail("storing the texture", attachment.get(), r);
  Lib3mfHandle texture;
  if ((r = NMR::lib3mf_model_addtexture2dfromattachment(model.get(), attachment.get(),
                                                        texture.out())) != 0)
    return fail("adding the texture2d", model.get(), r);
  if ((r = NMR::lib3mf_texture2d_setcontenttype(texture.get(), NMR::MODELTEXTURETYPE_PNG)) != 0)
    return fail("setting the texture type", texture.get(), r);
  DWORD texture_id = 0;
  if ((r = NMR::lib3mf_resource_getresourceid(texture.get(), &texture_id)) != 0)
    return fail("reading the texture id", texture.get(), r);

  Lib3mfHandle object;
  if ((r = NMR::lib3mf_model_addmeshobject(model.get(), object.out())) != 0)
    return fail("adding the mesh object", model.get(), r);
  if ((r = NMR::lib3mf_object_setnameutf8(object.get(), options.object_name.c_str())) != 0)
    return fail("naming the mesh object", object.get(), r);

  std::vector<NMR::MODELMESHVERTEX> vertices(static_cast<size_t>(print_V.rows()));
  for (Eigen::Index v = 0; v < print_V.rows(); ++v)
    for (int k = 0; k < 3; ++k)
      vertices[static_cast<size_t>(v)].m_fPosition[k] = static_cast<float>(print_V(v, k));
  const Eigen::Index num_faces = mesh.mesh.F.rows();
  std::vector<NMR::MODELMESHTRIANGLE> triangles(static_cast<size_t>(num_faces));
  std::vector<NMR::MODELMESHTEXTURE2D> tex_coords(static_cast<size_t>(num_faces));
  for (Eigen::Index f = 0; f < num_faces; ++f) {
    auto& tri = triangles[static_cast<size_t>(f)];
    auto& tc = tex_coords[static_cast<size_t>(f)];
    tc.m_nTextureID = texture_id;
    for (int k = 0; k < 3; ++k) {
      tri.m_nIndices[k] = static_cast<DWORD>(mesh.mesh.F(f, k));
      tc.m_fU[k] = static_cast<float>(mesh.uv(mesh.face_uv(f, k), 0));
      tc.m_fV[k] = static_cast<float>(mesh.uv(mesh.face_uv(f, k), 1));
    }
  }
  if ((r = NMR::lib3mf_meshobject_setgeometry(object.get(), vertices.data(),
                                              static_cast<DWORD>(vertices.size()), triangles.data(),
                                              static_cast<DWORD>(triangles.size()))) != 0)
    return fail("setting the geometry", object.get(), r);
  Lib3mfHandle properties;
  if ((r = NMR::lib3mf_meshobject_createpropertyhandler(object.get(), properties.out())) != 0)
    return fail("creating the property handler", object.get(), r);
  if ((r = NMR::lib3mf_propertyhandler_settexturearray(properties.get(), tex_coords.data())) != 0)
    return fail("setting the texture coordinates", properties.get(), r);
  // lib3mf requires an object-level default whenever triangles carry properties.
  Lib3mfHandle default_property;
  if ((r = NMR::lib3mf_object_createdefaultpropertyhandler(object.get(), default_property.out())) !=
      0)
    return fail("creating the default property", object.get(), r);
  if ((r = NMR::lib3mf_defaultpropertyhandler_settexture(default_property.get(), texture_id,
                                                         static_cast<float>(mesh.uv(0, 0)),
                                                         static_cast<float>(mesh.uv(0, 1)))) != 0)
    return fail("setting the default property", default_property.get(), r);

  Lib3mfHandle build_item;
  if ((r = NMR::lib3mf_model_addbuilditem(model.get(), object.get(), nullptr, build_item.out())) !=
      0)
    return fail("adding the build item", model.get(), r);

  Lib3mfHandle writer;
  if ((r = NMR::lib3mf_model_querywriter(model.get(), "3mf", writer.out())) != 0)
    return fail("creating the writer", model.get(), r);
  // lib3mf writes the package once, straight to a temporary beside the target.
  const std::filesystem::path temporary = temporary_path_for(path);
  if ((r = NMR::lib3mf_writer_writetofileutf8(writer.get(), temporary.c_str())) != 0) {
    std::error_code ignore;
    std::filesystem::remove(temporary, ignore);
    return fail("writing the package", writer.get(), r, PipelineErrc::kIo);
  }
  return commit_temporary(temporary, path);
}

}  // namespace cs
