// cs-random-annotations --first SEED --count N --out DIR: writes DIR/SEED.json and DIR/SEED.png,
// a random valid annotation file and its drawing per seed (random_annotations.h).
#include "tests/pipeline/build/random_annotations.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  long first = 0, count = 0;
  std::filesystem::path out;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string opt = argv[i];
    if (opt == "--first") first = std::strtol(argv[i + 1], nullptr, 10);
    if (opt == "--count") count = std::strtol(argv[i + 1], nullptr, 10);
    if (opt == "--out") out = argv[i + 1];
  }
  if (count <= 0 || out.empty()) {
    std::fprintf(stderr, "usage: cs-random-annotations --first SEED --count N --out DIR\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  for (long seed = first; seed < first + count; ++seed) {
    cs::testing::SeededChoices choices(static_cast<std::uint64_t>(seed));
    const cs::Annotations a = cs::testing::random_annotations(choices);
    const std::string stem = (out / std::to_string(seed)).string();
    std::ofstream(stem + ".json") << cs::write_annotations(a) << "\n";
    if (!cv::imwrite(stem + ".png", cs::testing::random_drawing(a, choices))) {
      std::fprintf(stderr, "cs-random-annotations: cannot write %s.png\n", stem.c_str());
      return 1;
    }
  }
  return 0;
}
