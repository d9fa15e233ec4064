// libFuzzer target: the whole build (modelling with its fallbacks, positioning, union, texture
// atlas and the printable toy) from a valid annotation file whose every choice (shapes, planes,
// landmarks, midlines, attach tree, twins, thickness, depth_offset) comes from the fuzzer's bytes
// through the property test's generator (tests/pipeline/build/random_annotations.h).
//
// Property checked on every input (contract cli.md, exit status): it builds into one closed,
// manifold, consistently oriented solid without self-intersections, and the printable toy is
// made. Anything else aborts, which libFuzzer reports as a crash with the input kept.
#include "pipeline/assemble_creature.h"
#include "pipeline/build_creature.h"
#include "pipeline/print/make_printable.h"
#include "tests/pipeline/build/random_annotations.h"

#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace {

class FuzzedChoices final : public cs::testing::Choices {
 public:
  explicit FuzzedChoices(FuzzedDataProvider& bytes) : bytes_(bytes) {}
  double uniform(double lo, double hi) override {
    return lo + (hi - lo) * bytes_.ConsumeProbability<double>();
  }

 private:
  FuzzedDataProvider& bytes_;
};

[[noreturn]] void fail(const char* stage, const std::string& what, const cs::Annotations& a) {
  std::fprintf(stderr, "build_fuzz: %s: %s\n--- annotations ---\n%s\n", stage, what.c_str(),
               cs::write_annotations(a).c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider bytes(data, size);
  FuzzedChoices choices(bytes);
  cs::testing::RandomAnnotationOptions options;
  options.max_parts = 4;  // a few seconds per input at most
  options.max_image = 512;
  const cs::Annotations a = cs::testing::random_annotations(choices, options);
  const cv::Mat drawing = cs::testing::random_drawing(a, choices);

  const cs::CreatureBuild built = cs::build_creature(a);
  if (!built.ok()) fail(built.failed_stage.c_str(), built.error, a);
  const cs::AssembledCreature assembled = cs::assemble_creature(a, drawing, built);
  if (!assembled.ok()) fail("assemble", assembled.error, a);
  if (!cs::is_one_clean_solid(assembled.checks))
    fail("assemble", "the creature is not one clean solid", a);
  std::vector<cs::PrintablePart> parts;
  for (const cs::PartAnnotation& p : a.parts) parts.push_back({p.name, p.parent});
  const cs::PrintableToy toy = cs::make_printable(assembled.textured, assembled.face_part, parts);
  if (!toy.ok()) fail("print", toy.error, a);
  return 0;
}
