// Reading photos and drawings safely, and writing files atomically.
//
// In: a file path (PNG or JPEG, any bit depth, gray/RGB/RGBA). Out: an 8-bit BGR image, with
// transparency composited over white, or an error. The pixel count is read from the file header
// before anything is decoded, so a huge or malformed file is refused without allocating it.
#pragma once

#include "pipeline/core/error.h"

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

// Width and height from a PNG or JPEG header; nullopt when the bytes are neither.
std::optional<cv::Size> probe_image_size(std::string_view bytes);

// A CV_8UC3 BGR image (never empty), or why the file cannot be used: kIo (missing, unreadable)
// or kFormat (not a PNG or JPEG, damaged, outside the options' limits).
PipelineExpected<cv::Mat> decode_image(std::string_view bytes,
                                       const ImageReadOptions& options = {});
PipelineExpected<cv::Mat> read_image(const std::filesystem::path& file,
                                     const ImageReadOptions& options = {});

// Writes to a temporary file beside `file`, then renames it into place. On failure (kIo; for a
// PNG that cannot be encoded kInvalidInput) nothing is left behind.
PipelineExpected<void> write_file_atomic(const std::filesystem::path& file, std::string_view bytes);
PipelineExpected<void> write_png_atomic(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace cs::capture
