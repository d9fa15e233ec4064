#include "tests/firmware_host/kiosk_photo_util.h"

#include <Model/COM/NMR_DLLInterfaces.h>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <sstream>

#include "pipeline/capture/photo_io.h"
#include "pipeline/capture/template_sheet.h"
#include "pipeline/io/annotations.h"
#include "tests/pipeline/capture/synthetic_photo.h"

namespace cs::testing {

cv::Point centred_on_sheet(cv::Size size) {
  const cv::Size sheet = capture::sheet_pixels(capture::PaperSize::kA4);
  return {(sheet.width - size.width) / 2, (sheet.height - size.height) / 2};
}

bool write_template_photo(const std::string& drawing_png, const std::string& photo_png,
                          cv::Point offset, double rotation_deg, double tilt_deg,
                          std::string* error) {
  const PipelineExpected<cv::Mat> drawing = capture::read_image(drawing_png);
  if (!drawing) {
    if (error) *error = drawing_png + ": " + drawing.error().message;
    return false;
  }
  cv::Mat sheet = capture::render_template_sheet(capture::PaperSize::kA4);
  const cv::Rect where(offset, drawing->size());
  if ((where & cv::Rect(cv::Point(0, 0), sheet.size())) != where) {
    if (error) *error = "the drawing does not fit on the sheet at that offset";
    return false;
  }
  // Ink only darkens paper: the drawing's white stays the sheet's white.
  cv::Mat region = sheet(where);
  cv::min(region, *drawing, region);
  capture::testing::PhotoSpec spec;
  spec.rotation_deg = rotation_deg;
  spec.tilt_x_deg = tilt_deg;
  spec.sheet_fraction = 0.72;
  const capture::testing::SyntheticPhoto photo = capture::testing::make_photo(sheet, spec);
  const auto written = capture::write_png_atomic(photo_png, photo.photo);
  if (!written && error) *error = written.error().message;
  return written.has_value();
}

bool write_empty_table_photo(const std::string& photo_png) {
  return cv::imwrite(photo_png, capture::testing::make_background(cv::Size(1600, 1200), 7));
}

bool write_annotations_on_sheet(const std::string& in, const std::string& out, cv::Point offset,
                                std::string* error) {
  AnnotationLoadResult loaded = load_annotations(in);
  if (!loaded.ok()) {
    if (error) *error = format_problem(in, loaded.problems.front());
    return false;
  }
  Annotations a = *loaded.annotations;
  const Point2 d(offset.x, offset.y);
  const cv::Size sheet = capture::sheet_pixels(capture::PaperSize::kA4);
  a.width = sheet.width;
  a.height = sheet.height;
  for (PartAnnotation& part : a.parts) {
    for (Point2& p : part.outline) p += d;
    for (Point2& p : part.midline) p += d;
    for (LandmarkPair& l : part.landmarks) l.first += d, l.second += d;
  }
  const std::string text = write_annotations(a);
  AnnotationLoadOptions options;
  options.drawing_size = Eigen::Vector2i(sheet.width, sheet.height);
  const AnnotationLoadResult checked = parse_annotations(text, options);
  if (!checked.ok()) {
    if (error) *error = format_problem(out, checked.problems.front());
    return false;
  }
  std::ofstream(out) << text;
  return true;
}

bool write_box_3mf(const std::string& path, double x_mm, double y_mm, double z_mm) {
  NMR::PLib3MFModel* model = nullptr;
  if (NMR::lib3mf_createmodel(&model) != 0) return false;
  bool ok = NMR::lib3mf_model_setunit(model, NMR::MODELUNIT_MILLIMETER) == 0;
  NMR::PLib3MFModelMeshObject* mesh = nullptr;
  NMR::PLib3MFModelBuildItem* item = nullptr;
  NMR::PLib3MFModelWriter* writer = nullptr;
  NMR::MODELMESHVERTEX v[8];
  for (int i = 0; i < 8; ++i) {
    v[i].m_fPosition[0] = static_cast<float>((i & 1) ? x_mm : 0);
    v[i].m_fPosition[1] = static_cast<float>((i & 2) ? y_mm : 0);
    v[i].m_fPosition[2] = static_cast<float>((i & 4) ? z_mm : 0);
  }
  const DWORD faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                              {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  NMR::MODELMESHTRIANGLE t[12];
  for (int i = 0; i < 12; ++i)
    for (int k = 0; k < 3; ++k) t[i].m_nIndices[k] = faces[i][k];
  ok = ok && NMR::lib3mf_model_addmeshobject(model, &mesh) == 0 &&
       NMR::lib3mf_meshobject_setgeometry(mesh, v, 8, t, 12) == 0 &&
       NMR::lib3mf_model_addbuilditem(model, mesh, nullptr, &item) == 0 &&
       NMR::lib3mf_model_querywriter(model, "3mf", &writer) == 0 &&
       NMR::lib3mf_writer_writetofileutf8(writer, path.c_str()) == 0;
  for (NMR::PLib3MFBase* p :
       {static_cast<NMR::PLib3MFBase*>(writer), static_cast<NMR::PLib3MFBase*>(item),
        static_cast<NMR::PLib3MFBase*>(mesh), static_cast<NMR::PLib3MFBase*>(model)})
    if (p) NMR::lib3mf_release(p);
  return ok;
}

}  // namespace cs::testing
