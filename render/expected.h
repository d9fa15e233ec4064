// A value or an error message: how render/ returns failures (no exception leaves the component).
// A small stand-in for C++23's std::expected<T, std::string>.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace cs::render {

// The error side, so that `return Unexpected{"why"};` converts to any Expected<T>.
struct Unexpected {
  std::string message;
};

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  Expected(Unexpected error) : state_(std::in_place_index<1>, std::move(error.message)) {}

  bool has_value() const { return state_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    assert(has_value());
    return std::get<0>(state_);
  }
  const T& value() const& {
    assert(has_value());
    return std::get<0>(state_);
  }
  T&& value() && {
    assert(has_value());
    return std::get<0>(std::move(state_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // Empty when there is a value.
  const std::string& error() const {
    static const std::string kNone;
    return has_value() ? kNone : std::get<1>(state_);
  }

 private:
  std::variant<T, std::string> state_;
};

// Success or an error message, for operations without a result.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Unexpected error) : error_(std::move(error.message)), ok_(false) {}
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const std::string& error() const { return error_; }

 private:
  std::string error_;
  bool ok_ = true;
};

}  // namespace cs::render
