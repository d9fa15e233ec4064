// cs::Expected behaves as the subset of std::expected it stands in for.
#include "common/expected.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace {

enum class Errc { kNone, kMissing, kBroken };
using Error = cs::Error<Errc>;

cs::Expected<int, Error> parse(const std::string& text) {
  if (text.empty()) return cs::Unexpected(Error{Errc::kMissing, "no text"});
  return static_cast<int>(text.size());
}

cs::Expected<void, Error> check(bool good) {
  if (!good) return cs::Unexpected(Error{Errc::kBroken, "broken"});
  return {};
}

TEST(Expected, HoldsAValueOrAnError) {
  const auto good = parse("abc");
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(*good, 3);
  EXPECT_EQ(good.value_or(7), 3);

  const auto bad = parse("");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Errc::kMissing);
  EXPECT_EQ(bad.error().message, "no text");
  EXPECT_EQ(bad.value_or(7), 7);
}

TEST(Expected, VoidCarriesOnlyTheError) {
  EXPECT_TRUE(check(true));
  const auto bad = check(false);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, Errc::kBroken);
}

TEST(Expected, MovesOnlyValuesAndConvertsErrors) {
  cs::Expected<std::unique_ptr<int>, std::string> owned = std::make_unique<int>(5);
  ASSERT_TRUE(owned);
  std::unique_ptr<int> taken = std::move(owned).value();
  EXPECT_EQ(*taken, 5);

  // A string literal converts to a string error, as std::expected's converting constructor does.
  cs::Expected<std::unique_ptr<int>, std::string> failed = cs::Unexpected("no memory");
  ASSERT_FALSE(failed);
  EXPECT_EQ(failed.error(), "no memory");
}

TEST(Expected, ArrowReachesTheValue) {
  cs::Expected<std::string, Error> text = std::string("kiosk");
  EXPECT_EQ(text->size(), 5u);
  text->append("!");
  EXPECT_EQ(*text, "kiosk!");
}

}  // namespace
