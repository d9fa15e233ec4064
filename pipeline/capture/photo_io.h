// Reading photos and drawings safely, and writing files atomically.
//
// In: a file path (PNG or JPEG, any bit depth, gray/RGB/RGBA). Out: an 8-bit BGR image, with
// transparency composited over white, or an error. The pixel count is read from the file header
// before anything is decoded, so a huge or malformed file is refused without allocating it.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cs::capture {

struct ImageReadOptions {
  std::int64_t max_pixels = 64'000'000;  // a 64 MP still is the largest accepted
  std::uintmax_t max_file_bytes = 256u << 20;
  int min_side = 16;
};

struct ImageReadResult {
  cv::Mat image;      // CV_8UC3 BGR, empty on error
  std::string error;  // why the file could not be used
  bool ok() const { return !image.empty(); }
};

// Width and height from a PNG or JPEG header; nullopt when the bytes are neither.
std::optional<cv::Size> probe_image_size(std::string_view bytes);

ImageReadResult decode_image(std::string_view bytes, const ImageReadOptions& options = {});
ImageReadResult read_image(const std::filesystem::path& file, const ImageReadOptions& options = {});

// Writes to a temporary file beside `file`, then renames it into place. On failure nothing is
// left behind and `error` says why.
bool write_file_atomic(const std::filesystem::path& file, std::string_view bytes,
                       std::string* error = nullptr);
bool write_png_atomic(const std::filesystem::path& file, const cv::Mat& image,
                      std::string* error = nullptr);

}  // namespace cs::capture
