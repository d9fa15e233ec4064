// creatureshop capture --photo PHOTO.(jpg|png) --out DRAWING.png [--calibration CAMERA.yaml]
//
// shared/contracts/cli.md: exit 0 when DRAWING.png was written (atomically), 2 when the photo is
// refused (first stderr line: the child-facing instruction; nothing written), 1 on an internal
// failure.
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

#include "cli/commands.h"
#include "pipeline/capture/camera_calibration.h"
#include "pipeline/capture/capture.h"
#include "pipeline/capture/photo_io.h"

namespace cs::cli {

namespace {

void capture_usage() {
  std::fputs(
      "usage: creatureshop capture --photo PHOTO.(jpg|png) --out DRAWING.png"
      " [--calibration CAMERA.yaml]\n",
      stderr);
}

int capture_main(int argc, char** argv) {
  std::optional<std::string> photo, out, calibration_file;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto value = [&](std::optional<std::string>& into) {
      if (i + 1 >= argc) return false;
      into = argv[++i];
      return true;
    };
    bool ok = false;
    if (std::strcmp(a, "--photo") == 0)
      ok = value(photo);
    else if (std::strcmp(a, "--out") == 0)
      ok = value(out);
    else if (std::strcmp(a, "--calibration") == 0)
      ok = value(calibration_file);
    else if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      capture_usage();
      return 0;
    }
    if (!ok) {
      std::fprintf(stderr, "creatureshop capture: bad argument '%s'\n", a);
      capture_usage();
      return 2;
    }
  }
  if (!photo || !out) {
    std::fputs("creatureshop capture: --photo and --out are required\n", stderr);
    capture_usage();
    return 2;
  }

  capture::CaptureOptions options;
  if (calibration_file) {
    PipelineExpected<capture::CameraCalibration> loaded =
        capture::load_calibration(*calibration_file);
    if (!loaded) {
      std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
      return 2;
    }
    options.calibration = std::move(*loaded);
  }

  const PipelineExpected<cv::Mat> read = capture::read_image(*photo);
  if (!read) {
    std::fprintf(stderr, "%s\n%s: %s\n",
                 std::string(capture::refusal_message(capture::Refusal::kUnreadable)).c_str(),
                 photo->c_str(), read.error().message.c_str());
    return 2;
  }
  const capture::CaptureResult result = capture::capture_drawing(*read, options);
  if (!result.internal_error.empty()) {
    std::fprintf(stderr, "creatureshop capture: %s\n", result.internal_error.c_str());
    return 1;
  }
  if (result.refusal != capture::Refusal::kNone || result.drawing.empty()) {
    std::fprintf(stderr, "%s\n%s: %s: %s\n",
                 std::string(capture::refusal_message(result.refusal)).c_str(), photo->c_str(),
                 std::string(capture::refusal_name(result.refusal)).c_str(), result.detail.c_str());
    return 2;
  }
  if (auto written = capture::write_png_atomic(*out, result.drawing); !written) {
    std::fprintf(stderr, "creatureshop capture: %s\n", written.error().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int run_capture(int argc, char** argv) {
  try {
    return capture_main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "creatureshop capture: internal error: %s\n", e.what());
  } catch (...) {
    std::fputs("creatureshop capture: internal error\n", stderr);
  }
  return 1;
}

}  // namespace cs::cli
