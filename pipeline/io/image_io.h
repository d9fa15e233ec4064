// Reading the perspective-corrected drawing (PNG or JPEG, 8-bit RGB or RGBA).
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace cs {

struct DrawingImage {
  cv::Mat pixels;     // CV_8UC3 (BGR) or CV_8UC4 (BGRA)
  std::string error;  // "what", without the file name; empty on success
  bool ok() const { return error.empty(); }
};

DrawingImage load_drawing(const std::filesystem::path& file);

}  // namespace cs
