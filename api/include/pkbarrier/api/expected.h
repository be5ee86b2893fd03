// A value or an error (C++17 stand-in for std::expected). Plain value type: copyable
// when T and E are, no shared state, safe to use from any thread.
#ifndef PKBARRIER_API_EXPECTED_H_
#define PKBARRIER_API_EXPECTED_H_

#include <stdexcept>
#include <utility>
#include <variant>

namespace pkbarrier::api {

// Wraps an error so that Expected<T, E> can be built from it even when T and E convert
// into each other.
template <typename E>
struct Unexpected {
  E error;
};
template <typename E>
Unexpected<E> MakeUnexpected(E error) {
  return Unexpected<E>{std::move(error)};
}

template <typename T, typename E>
class Expected {
 public:
  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  Expected(Unexpected<E> error)                                               // NOLINT
      : storage_(std::in_place_index<1>, std::move(error.error)) {}

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  // value() on an error (or error() on a value) throws std::logic_error: a caller bug.
  const T& value() const& { return Get<0>(); }
  T& value() & { return Get<0>(); }
  T&& value() && { return std::move(Get<0>()); }
  const E& error() const& { return Get<1>(); }
  E& error() & { return Get<1>(); }

 private:
  template <std::size_t I>
  const auto& Get() const {
    if (storage_.index() != I) throw std::logic_error("Expected: wrong alternative accessed");
    return std::get<I>(storage_);
  }
  template <std::size_t I>
  auto& Get() {
    if (storage_.index() != I) throw std::logic_error("Expected: wrong alternative accessed");
    return std::get<I>(storage_);
  }

  std::variant<T, E> storage_;
};

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_EXPECTED_H_
