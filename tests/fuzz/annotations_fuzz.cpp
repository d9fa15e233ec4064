// libFuzzer target: the annotation loader on arbitrary bytes.
//
// Properties checked on every input: parse_annotations returns (no crash, no sanitizer report,
// no exception), a result carries annotations exactly when it has no problem, and every
// accepted file round-trips: write_annotations gives a file that is accepted again, with the
// same resolved parents and twins, and writing that again gives the same bytes.
#include "pipeline/io/annotations.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

[[noreturn]] void fail(const char* what, const cs::AnnotationLoadResult& r,
                       const std::string& text) {
  std::fprintf(stderr, "annotations_fuzz: %s\n", what);
  for (const cs::Problem& p : r.problems)
    std::fprintf(stderr, "  %s\n", cs::format_problem("written", p).c_str());
  std::fprintf(stderr, "--- written file ---\n%s\n", text.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const cs::AnnotationLoadResult first = cs::parse_annotations(text);
  if (first.annotations.has_value() == !first.problems.empty())
    fail("ok() inconsistent", first, "");
  for (const cs::Problem& p : first.problems) {
    const std::string line = cs::format_problem("f", p);
    if (line.find('\n') != std::string::npos) fail("problem line holds a newline", first, line);
  }
  if (!first.ok()) return 0;

  const cs::Annotations& a = *first.annotations;
  const std::string written = cs::write_annotations(a);
  cs::AnnotationLoadOptions same_size;
  same_size.drawing_size = Eigen::Vector2i(a.width, a.height);
  const cs::AnnotationLoadResult second = cs::parse_annotations(written, same_size);
  if (!second.ok()) fail("written annotations are rejected", second, written);
  const cs::Annotations& b = *second.annotations;
  if (b.parts.size() != a.parts.size()) fail("part count changed", second, written);
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    if (a.parts[i].name != b.parts[i].name || a.parts[i].outline != b.parts[i].outline ||
        a.parts[i].parent != b.parts[i].parent || a.parts[i].twin != b.parts[i].twin)
      fail("part changed in the round trip", second, written);
  }
  if (cs::write_annotations(b) != written) fail("writing is not idempotent", second, written);
  return 0;
}
