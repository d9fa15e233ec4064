#include "pipeline/io/image_io.h"

#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <vector>

namespace cs {

DrawingImage load_drawing(const std::filesystem::path& file) {
  DrawingImage out;
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec || !std::filesystem::is_regular_file(file, ec)) {
    out.error = "cannot read the file";
    return out;
  }
  if (size > (256u << 20)) {
    out.error = "file is larger than 256 MiB";
    return out;
  }
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    out.error = "cannot read the file";
    return out;
  }
  const bool png =
      size >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G';
  const bool jpeg = size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
  if (!png && !jpeg) {
    out.error = "not a PNG or JPEG image";
    return out;
  }
  try {
    cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (decoded.empty()) {
      out.error = "the image data is damaged or cannot be decoded";
      return out;
    }
    if (decoded.depth() != CV_8U || (decoded.channels() != 3 && decoded.channels() != 4)) {
      out.error = "must be 8-bit RGB or RGBA (this image has " +
                  std::to_string(decoded.channels()) + " channel(s) of " +
                  (decoded.depth() == CV_8U ? "8" : "16 or more") + " bits)";
      return out;
    }
    out.pixels = decoded;
  } catch (const cv::Exception& e) {
    out.error = "the image cannot be decoded";
  }
  return out;
}

}  // namespace cs
