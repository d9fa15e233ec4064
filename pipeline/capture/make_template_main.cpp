// cs_make_template OUT_DIR: writes template_a4.png and template_letter.png, the printable
// template sheets (150 dpi, landscape; print at 100 % scale, "actual size").
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/capture/template_sheet.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fputs("usage: cs_make_template OUT_DIR\n", stderr);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 9, cv::IMWRITE_PNG_BILEVEL, 1};
    for (auto paper : {cs::capture::PaperSize::kA4, cs::capture::PaperSize::kLetter}) {
      const std::string name =
          paper == cs::capture::PaperSize::kA4 ? "template_a4.png" : "template_letter.png";
      const auto tmp = dir / (name + ".tmp.png");
      cv::Mat gray;
      cv::extractChannel(cs::capture::render_template_sheet(paper), gray, 0);
      if (!cv::imwrite(tmp.string(), gray, png)) {
        std::fprintf(stderr, "cs_make_template: cannot write %s\n", tmp.c_str());
        return 1;
      }
      std::filesystem::rename(tmp, dir / name);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cs_make_template: %s\n", e.what());
    return 1;
  }
}
