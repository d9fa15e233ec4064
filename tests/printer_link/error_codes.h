// The code and the message of a failed printer_link call (QueueError, DriverError), for test
// expectations: EXPECT_EQ(code_of(queue.approve(id)), QueueErrc::kNotFound).
#pragma once

#include <optional>
#include <string>

#include "common/expected.h"

namespace cs::testing {

// nullopt when the call succeeded.
template <class T, class Code>
std::optional<Code> code_of(const cs::Expected<T, cs::Error<Code>>& result) {
  if (result) return std::nullopt;
  return result.error().code;
}

// "" when the call succeeded.
template <class T, class Code>
std::string message_of(const cs::Expected<T, cs::Error<Code>>& result) {
  return result ? std::string() : result.error().message;
}

}  // namespace cs::testing
