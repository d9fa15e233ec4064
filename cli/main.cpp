#include <cstdio>
#include <cstring>
#include <exception>

#include "cli/commands.h"

namespace {
void print_usage() {
  std::fputs(
      "usage: creatureshop build --image DRAWING.png --annotations ANNOTATIONS.json --out DIR\n"
      "                          [--print-height-mm 80] [--texture-size 2048] [--no-inpaint]\n"
      "                          [--printer fdm|polyjet|binder-jet] [--icc-profile FILE]\n"
      "                          [--colour-boost 0..1] [--threads N] [--quiet]\n"
      "       creatureshop capture --photo PHOTO.(jpg|png) --out DRAWING.png\n"
      "       creatureshop suggest --image DRAWING.png --out ANNOTATIONS.json\n",
      stderr);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage();
    return 2;
  }
  try {
    const char* command = argv[1];
    if (std::strcmp(command, "build") == 0) return cs::cli::run_build(argc - 1, argv + 1);
    if (std::strcmp(command, "capture") == 0) return cs::cli::run_capture(argc - 1, argv + 1);
    if (std::strcmp(command, "suggest") == 0) return cs::cli::run_suggest(argc - 1, argv + 1);
    if (std::strcmp(command, "--help") == 0 || std::strcmp(command, "-h") == 0) {
      print_usage();
      return 0;
    }
    std::fprintf(stderr, "creatureshop: unknown command '%s'\n", command);
    print_usage();
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "creatureshop: internal error: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "creatureshop: internal error\n");
    return 1;
  }
}
