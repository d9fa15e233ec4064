#include "pipeline/capture/photo_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

namespace cs::capture {

namespace {
std::uint32_t be32(std::string_view b, size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3]));
}
unsigned be16(std::string_view b, size_t at) {
  return (static_cast<unsigned>(static_cast<unsigned char>(b[at])) << 8) |
         static_cast<unsigned>(static_cast<unsigned char>(b[at + 1]));
}
}  // namespace

std::optional<cv::Size> probe_image_size(std::string_view b) {
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (b.size() >= 24 && std::memcmp(b.data(), kPng, 8) == 0 && b.substr(12, 4) == "IHDR") {
    const std::uint32_t w = be32(b, 16), h = be32(b, 20);
    if (w == 0 || h == 0 || w > (1u << 30) || h > (1u << 30)) return std::nullopt;
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
  }
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF &&
      static_cast<unsigned char>(b[1]) == 0xD8) {
    size_t at = 2;
    while (at + 4 <= b.size()) {
      if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
      const unsigned marker = static_cast<unsigned char>(b[at + 1]);
      if (marker == 0xFF) {  // fill byte
        ++at;
        continue;
      }
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
        at += 2;
        continue;
      }
      const unsigned len = be16(b, at + 2);
      if (len < 2) return std::nullopt;
      const bool sof =
          marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) {
        if (at + 9 > b.size()) return std::nullopt;
        const unsigned h = be16(b, at + 5), w = be16(b, at + 7);
        if (w == 0 || h == 0) return std::nullopt;
        return cv::Size(static_cast<int>(w), static_cast<int>(h));
      }
      at += 2 + len;
    }
  }
  return std::nullopt;
}

PipelineExpected<cv::Mat> decode_image(std::string_view bytes, const ImageReadOptions& o) {
  const auto size = probe_image_size(bytes);
  if (!size) {
    return pipeline_error(PipelineErrc::kFormat,
                          bytes.empty() ? "the file is empty" : "not a PNG or JPEG image");
  }
  const std::int64_t pixels = static_cast<std::int64_t>(size->width) * size->height;
  if (pixels > o.max_pixels) {
    return pipeline_error(PipelineErrc::kFormat,
                          "the image is " + std::to_string(size->width) + " x " +
                              std::to_string(size->height) + " pixels, more than the " +
                              std::to_string(o.max_pixels / 1'000'000) + " megapixels accepted");
  }
  if (size->width < o.min_side || size->height < o.min_side) {
    return pipeline_error(PipelineErrc::kFormat, "the image is too small (" +
                                                     std::to_string(size->width) + " x " +
                                                     std::to_string(size->height) + " pixels)");
  }
  try {
    const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    cv::Mat img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
    if (img.empty()) {
      return pipeline_error(PipelineErrc::kFormat, "the image data is damaged");
    }
    if (img.size() != *size) {
      return pipeline_error(PipelineErrc::kFormat, "the image header and data disagree");
    }
    if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 257.0);
    if (img.depth() != CV_8U) {
      return pipeline_error(PipelineErrc::kFormat, "unsupported pixel format");
    }
    cv::Mat bgr;
    switch (img.channels()) {
      case 1:
        cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
        break;
      case 3:
        bgr = img;
        break;
      case 4: {
        // Composite over white paper.
        bgr.create(img.size(), CV_8UC3);
        for (int y = 0; y < img.rows; ++y) {
          const auto* s = img.ptr<cv::Vec4b>(y);
          auto* d = bgr.ptr<cv::Vec3b>(y);
          for (int x = 0; x < img.cols; ++x) {
            const int a = s[x][3];
            for (int c = 0; c < 3; ++c)
              d[x][c] = static_cast<uchar>((s[x][c] * a + 255 * (255 - a) + 127) / 255);
          }
        }
        break;
      }
      default:
        return pipeline_error(PipelineErrc::kFormat, "unsupported channel count");
    }
    return bgr;
  } catch (const std::exception& e) {
    return pipeline_error(PipelineErrc::kFormat,
                          std::string("the image cannot be decoded: ") + e.what());
  }
}

PipelineExpected<cv::Mat> read_image(const std::filesystem::path& file, const ImageReadOptions& o) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return pipeline_error(PipelineErrc::kIo, "no such file");
  }
  const auto bytes = std::filesystem::file_size(file, ec);
  if (ec) {
    return pipeline_error(PipelineErrc::kIo, "cannot be read: " + ec.message());
  }
  if (bytes > o.max_file_bytes) {
    return pipeline_error(PipelineErrc::kFormat,
                          "the file is too large (" + std::to_string(bytes >> 20) + " MiB)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return pipeline_error(PipelineErrc::kIo, "cannot be opened");
  }
  std::string data(static_cast<size_t>(bytes), '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  if (static_cast<std::uintmax_t>(in.gcount()) != bytes) {
    return pipeline_error(PipelineErrc::kIo, "cannot be read completely");
  }
  return decode_image(data, o);
}

PipelineExpected<void> write_file_atomic(const std::filesystem::path& file,
                                         std::string_view bytes) {
  const std::filesystem::path dir = file.parent_path().empty() ? "." : file.parent_path();
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string tmp_name(".");
  tmp_name += file.filename().string();
  tmp_name += ".tmp";
  tmp_name += std::to_string(::getpid());
  const std::filesystem::path tmp = dir / tmp_name;
  auto fail = [&](const std::string& why) {
    ::unlink(tmp.c_str());
    return pipeline_error(PipelineErrc::kIo, why);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail("cannot create " + tmp.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return fail("cannot write " + tmp.string() + ": " + why);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) return fail("cannot flush " + tmp.string());
  if (::rename(tmp.c_str(), file.c_str()) != 0)
    return fail("cannot rename to " + file.string() + ": " + std::strerror(errno));
  return {};
}

PipelineExpected<void> write_png_atomic(const std::filesystem::path& file, const cv::Mat& image) {
  std::vector<uchar> buf;
  try {
    if (!cv::imencode(".png", image, buf, {cv::IMWRITE_PNG_COMPRESSION, 6}))
      return pipeline_error(PipelineErrc::kInvalidInput, "PNG encoding failed");
  } catch (const std::exception& e) {
    return pipeline_error(PipelineErrc::kInvalidInput,
                          std::string("PNG encoding failed: ") + e.what());
  }
  return write_file_atomic(file,
                           std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace cs::capture
