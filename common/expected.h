// A value or an error: how every component of the kiosk returns failures. No exception leaves a
// component. Shaped like C++23's std::expected<T, E> (the names and the semantics of the subset
// used here), so that it can become that type once the project moves to C++23.
//
// The error side is a component's own error: `cs::Error<Errc>`, a domain code from the
// component's enum plus a message for people (see docs/architecture.md, "Errors").
#pragma once

#include <cassert>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace cs {

// The error side of an Expected, so that `return Unexpected(error);` converts to any
// Expected<T, E> whose E can be built from the error.
template <class E>
class Unexpected {
 public:
  template <class G = E>
  requires std::is_constructible_v<E, G&&>
  constexpr explicit Unexpected(G&& error) : error_(std::forward<G>(error)) {}
  constexpr const E& error() const& { return error_; }
  constexpr E& error() & { return error_; }
  constexpr E&& error() && { return std::move(error_); }

 private:
  E error_;
};
template <class E>
Unexpected(E) -> Unexpected<E>;

// A component's error: which kind of failure (the component's enum) and what to tell a person.
template <class Code>
struct Error {
  Code code{};
  std::string message;
};

template <class T, class E>
class [[nodiscard]] Expected {
 public:
  using value_type = T;
  using error_type = E;

  template <class U = T>
  requires std::is_constructible_v<T, U&&> &&
      (!std::is_same_v<std::remove_cvref_t<U>, Expected>)constexpr Expected(U&& value)
      : state_(std::in_place_index<0>, std::forward<U>(value)) {}
  template <class G>
  requires std::is_constructible_v<E, const G&>
  constexpr Expected(const Unexpected<G>& error) : state_(std::in_place_index<1>, error.error()) {}
  template <class G>
  requires std::is_constructible_v<E, G&&>
  constexpr Expected(Unexpected<G>&& error)
      : state_(std::in_place_index<1>, std::move(error).error()) {}

  constexpr bool has_value() const { return state_.index() == 0; }
  constexpr explicit operator bool() const { return has_value(); }

  constexpr T& value() & { return checked_value(*this); }
  constexpr const T& value() const& { return checked_value(*this); }
  constexpr T&& value() && { return std::move(checked_value(*this)); }
  constexpr T& operator*() & { return value(); }
  constexpr const T& operator*() const& { return value(); }
  constexpr T&& operator*() && { return std::move(*this).value(); }
  constexpr T* operator->() { return &value(); }
  constexpr const T* operator->() const { return &value(); }
  template <class U>
  constexpr T value_or(U&& fallback) const& {
    return has_value() ? value() : static_cast<T>(std::forward<U>(fallback));
  }

  // Only when there is no value.
  constexpr const E& error() const& {
    assert(!has_value());
    return std::get<1>(state_);
  }
  constexpr E& error() & {
    assert(!has_value());
    return std::get<1>(state_);
  }

 private:
  template <class Self>
  static constexpr auto& checked_value(Self& self) {
    assert(self.has_value());
    return std::get<0>(self.state_);
  }

  std::variant<T, E> state_;
};

// Success or an error, for operations without a result (std::expected<void, E>).
template <class E>
class [[nodiscard]] Expected<void, E> {
 public:
  using value_type = void;
  using error_type = E;

  constexpr Expected() = default;
  template <class G>
  requires std::is_constructible_v<E, const G&>
  constexpr Expected(const Unexpected<G>& error) : error_(error.error()), ok_(false) {}
  template <class G>
  requires std::is_constructible_v<E, G&&>
  constexpr Expected(Unexpected<G>&& error) : error_(std::move(error).error()), ok_(false) {}

  constexpr bool has_value() const { return ok_; }
  constexpr explicit operator bool() const { return ok_; }
  constexpr void value() const { assert(ok_); }

  // Only when there is no value.
  constexpr const E& error() const& {
    assert(!ok_);
    return error_;
  }
  constexpr E& error() & {
    assert(!ok_);
    return error_;
  }

 private:
  E error_{};
  bool ok_ = true;
};

}  // namespace cs
