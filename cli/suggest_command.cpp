// creatureshop suggest --image DRAWING.png --out ANNOTATIONS.json
//
// shared/contracts/cli.md: writes the suggested annotations (the character's outline as one
// part, its eye pair with "auto" symmetry where found), checked by the annotation loader before
// they are written atomically. Exit 0 written, 2 refused (first stderr line: the child-facing
// message; nothing written), 1 internal failure.
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

#include "cli/commands.h"
#include "pipeline/capture/capture.h"
#include "pipeline/capture/photo_io.h"
#include "pipeline/capture/suggest_annotations.h"
#include "pipeline/io/annotations.h"

namespace cs::cli {

namespace {

void suggest_usage() {
  std::fputs("usage: creatureshop suggest --image DRAWING.png --out ANNOTATIONS.json\n", stderr);
}

int suggest_main(int argc, char** argv) {
  std::optional<std::string> image, out;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto value = [&](std::optional<std::string>& into) {
      if (i + 1 >= argc) return false;
      into = argv[++i];
      return true;
    };
    bool ok = false;
    if (std::strcmp(a, "--image") == 0)
      ok = value(image);
    else if (std::strcmp(a, "--out") == 0)
      ok = value(out);
    else if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      suggest_usage();
      return 0;
    }
    if (!ok) {
      std::fprintf(stderr, "creatureshop suggest: bad argument '%s'\n", a);
      suggest_usage();
      return 2;
    }
  }
  if (!image || !out) {
    std::fputs("creatureshop suggest: --image and --out are required\n", stderr);
    suggest_usage();
    return 2;
  }
  // Drawings up to 64 megapixels (the default limit): larger ones are refused rather than
  // risking the memory of the kiosk.
  const PipelineExpected<cv::Mat> read = capture::read_image(*image);
  if (!read) {
    std::fprintf(stderr, "%s: %s\n", image->c_str(), read.error().message.c_str());
    return 2;
  }
  if (read->cols > 16384 || read->rows > 16384) {
    std::fprintf(stderr, "%s: the drawing is larger than 16384 pixels on a side\n", image->c_str());
    return 2;
  }
  const capture::Suggestion s = capture::suggest_annotations(*read);
  if (!s.annotations) {
    std::fprintf(stderr, "%s\n%s: no character found on the paper\n",
                 std::string(capture::refusal_message(capture::Refusal::kBlank)).c_str(),
                 image->c_str());
    return 2;
  }
  const std::string text = cs::write_annotations(*s.annotations);
  cs::AnnotationLoadOptions check;
  check.drawing_size = Eigen::Vector2i(read->cols, read->rows);
  const auto loaded = cs::parse_annotations(text, check);
  if (!loaded.ok()) {
    std::fputs("creatureshop suggest: internal error: the suggestion does not pass the loader\n",
               stderr);
    for (const auto& p : loaded.problems)
      std::fprintf(stderr, "%s\n", cs::format_problem(*out, p).c_str());
    return 1;
  }
  if (auto written = capture::write_file_atomic(*out, text); !written) {
    std::fprintf(stderr, "creatureshop suggest: %s\n", written.error().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int run_suggest(int argc, char** argv) {
  try {
    return suggest_main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "creatureshop suggest: internal error: %s\n", e.what());
  } catch (...) {
    std::fputs("creatureshop suggest: internal error\n", stderr);
  }
  return 1;
}

}  // namespace cs::cli
