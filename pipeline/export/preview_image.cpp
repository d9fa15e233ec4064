#include "pipeline/export/preview_image.h"

#include "pipeline/io/atomic_file.h"

#include <opencv2/freetype.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace cs {
namespace {

// A soft elliptical shadow under the covered pixels of `mask`, darkening `area` (the panel and
// the space below it, where the shadow may fade out) in place.
void draw_contact_shadow(cv::Mat area, const cv::Mat& mask) {
  cv::Mat points;
  cv::findNonZero(mask, points);
  if (points.empty()) return;
  const cv::Rect box = cv::boundingRect(points);
  const cv::Size axes(std::max(box.width * 42 / 100, 2), std::max(box.width / 18, 2));
  const cv::Point centre(box.x + box.width / 2, box.y + box.height - axes.height / 2);
  cv::Mat shade(area.size(), CV_32F, cv::Scalar(0));
  cv::ellipse(shade, centre, axes, 0, 0, 360, cv::Scalar(1), cv::FILLED, cv::LINE_AA);
  const int blur = std::max(3, axes.height | 1);
  cv::GaussianBlur(shade, shade, cv::Size(blur * 2 + 1, blur * 2 + 1), 0);
  cv::Mat area_f;
  area.convertTo(area_f, CV_32FC3);
  cv::Mat factor;
  cv::merge(std::vector<cv::Mat>(3, 1.0f - 0.25f * shade), factor);
  area_f = area_f.mul(factor);
  area_f.convertTo(area, CV_8UC3);
}

// The render (BGR already blended into `background` at the edges, alpha = coverage) over a panel
// that may differ from that background (the shadow): out = render + (1 - a) (panel - bg).
void composite(cv::Mat& panel, const cv::Mat& render_bgra, const cv::Scalar& background) {
  for (int r = 0; r < panel.rows; ++r) {
    auto* out = panel.ptr<cv::Vec3b>(r);
    const auto* in = render_bgra.ptr<cv::Vec4b>(r);
    for (int c = 0; c < panel.cols; ++c) {
      const float keep = 1.0f - in[c][3] / 255.0f;
      for (int k = 0; k < 3; ++k) {
        const float v = in[c][k] + keep * (out[c][k] - static_cast<float>(background[k]));
        out[c][k] = cv::saturate_cast<uchar>(v);
      }
    }
  }
}

void draw_label(cv::Mat& canvas, const std::string& text, cv::Rect band, const cv::Scalar& colour,
                cv::freetype::FreeType2* font) {
  if (text.empty()) return;
  const int height = std::max(10, band.height * 9 / 20);
  // The vertical placement comes from a fixed reference string so that all labels share one
  // baseline whatever their descenders.
  int baseline = 0;
  if (font != nullptr) {
    const cv::Size reference = font->getTextSize("Hg", height, -1, &baseline);
    int text_baseline = 0;
    const cv::Size size = font->getTextSize(text, height, -1, &text_baseline);
    const cv::Point origin(band.x + (band.width - size.width) / 2,
                           band.y + (band.height + reference.height) / 2 - baseline / 2);
    font->putText(canvas, text, origin, height, colour, -1, cv::LINE_AA, true);
    return;
  }
  const double font_scale = height / 30.0;
  const cv::Size reference =
      cv::getTextSize("H", cv::FONT_HERSHEY_DUPLEX, font_scale, 1, &baseline);
  int text_baseline = 0;
  const cv::Size size =
      cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, font_scale, 1, &text_baseline);
  cv::putText(canvas, text,
              cv::Point(band.x + (band.width - size.width) / 2,
                        band.y + (band.height + reference.height) / 2),
              cv::FONT_HERSHEY_DUPLEX, font_scale, colour, 1, cv::LINE_AA);
}

}  // namespace

std::vector<PreviewView> default_preview_views() {
  std::vector<PreviewView> views(3);
  views[0].label = "As drawn";
  views[1].label = "From the left";
  views[1].orbit.yaw_degrees = -40;
  views[1].orbit.pitch_degrees = 15;
  views[2].label = "From the right";
  views[2].orbit.yaw_degrees = 40;
  views[2].orbit.pitch_degrees = 15;
  return views;
}

PipelineExpected<cv::Mat> compose_preview(MeshRenderer& renderer, const TexturedMesh& mesh,
                                          const PreviewOptions& options) {
  if (options.views.empty()) {
    return pipeline_error(PipelineErrc::kInvalidInput, "preview: no views asked for");
  }
  if (options.panel_size < 32 || options.panel_size > 4096 || options.gutter < 0 ||
      options.gutter > options.panel_size) {
    return pipeline_error(PipelineErrc::kInvalidInput,
                          "preview: panel size " + std::to_string(options.panel_size) +
                              " / gutter " + std::to_string(options.gutter) + " out of range");
  }
  if (std::string why = check_renderable(mesh); !why.empty()) {
    return pipeline_error(PipelineErrc::kInvalidInput, "preview: " + why);
  }
  const int panel = options.panel_size;
  const cv::Size panel_size(panel, panel);

  // Views with the same shading go to the renderer together (one upload each group).
  std::vector<MeshRender> renders(options.views.size());
  for (size_t i = 0; i < options.views.size(); ++i) {
    if (!renders[i].image.empty()) continue;
    std::vector<size_t> group;
    std::vector<MeshCamera> cameras;
    for (size_t j = i; j < options.views.size(); ++j) {
      if (options.views[j].shading != options.views[i].shading ||
          options.views[j].ambient != options.views[i].ambient) {
        continue;
      }
      group.push_back(j);
      cameras.push_back(orbit_camera(mesh.mesh, panel_size, options.views[j].orbit));
    }
    MeshRenderOptions render_options;
    render_options.shading = options.views[i].shading;
    render_options.ambient = options.views[i].ambient;
    render_options.background = options.background;
    std::vector<PipelineExpected<MeshRender>> out = renderer.render(mesh, cameras, render_options);
    if (out.size() != group.size()) {
      return pipeline_error(PipelineErrc::kRender, "preview: the renderer returned " +
                                                       std::to_string(out.size()) + " images for " +
                                                       std::to_string(group.size()) + " views");
    }
    for (size_t k = 0; k < group.size(); ++k) {
      if (!out[k]) {
        return pipeline_error(
            out[k].error().code,
            "preview: view '" + options.views[group[k]].label + "': " + out[k].error().message);
      }
      renders[group[k]] = std::move(*out[k]);
    }
  }

  const int gutter = options.gutter;
  const int label_band = options.labels ? std::max(24, panel / 12) : 0;
  const int n = static_cast<int>(options.views.size());
  const int width = n * panel + (n + 1) * gutter;
  const int height = panel + label_band + 2 * gutter;
  cv::Mat canvas(height, width, CV_8UC3, options.background);

  cv::Ptr<cv::freetype::FreeType2> font;
  if (options.labels && !options.font_file.empty()) {
    try {  // OpenCV reports a missing or bad font file by throwing
      font = cv::freetype::createFreeType2();
      font->loadFontData(options.font_file, 0);
    } catch (const cv::Exception&) {
      font.release();
    }
  }
  for (int i = 0; i < n; ++i) {
    const cv::Rect area(gutter + i * (panel + gutter), gutter, panel, panel);
    if (options.contact_shadow) {
      // Over the panel and its gutter below, so that the shadow never ends in a hard edge.
      const cv::Rect shadow_area(area.x, area.y, panel, std::min(panel + gutter, height - area.y));
      draw_contact_shadow(canvas(shadow_area), renders[i].mask);
    }
    cv::Mat view = canvas(area);
    composite(view, renders[i].image, options.background);
    if (options.labels) {
      draw_label(canvas, options.views[i].label,
                 cv::Rect(area.x, area.y + panel, panel, label_band), options.label_colour,
                 font.get());
    }
  }
  return canvas;
}

PipelineExpected<void> write_preview_png(const std::filesystem::path& file, const cv::Mat& image) {
  if (image.empty())
    return pipeline_error(PipelineErrc::kInvalidInput,
                          "preview: nothing to write to " + file.string());
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".png", image, bytes))
      return pipeline_error(PipelineErrc::kFormat, "preview: PNG encoding failed");
  } catch (const cv::Exception& e) {
    return pipeline_error(PipelineErrc::kFormat,
                          std::string("preview: PNG encoding failed: ") + e.what());
  }
  return write_file_atomically(
      file, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace cs
