#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace amr::core {

/// What went wrong, coarse enough to branch on; the message carries the detail.
enum class ErrorCode {
  invalid_argument,  ///< a value outside its documented domain (NaN pose, bad size, ...)
  out_of_range,      ///< an index or coordinate outside a grid or table
  parse_error,       ///< a file or message that does not follow its format
  io_error,          ///< the operating system refused (open, read, socket, ...)
  not_supported,     ///< the platform lacks a feature (e.g. no AF_CAN in this kernel)
  timeout,           ///< a deadline passed
  state_error,       ///< the operation is not allowed in the current state
  not_found,         ///< a named thing does not exist
};

std::string_view to_string(ErrorCode code) noexcept;

/// An error at a module boundary. The message names the file / field / value where one exists.
struct Error {
  ErrorCode code = ErrorCode::invalid_argument;
  std::string message;
};

/// An expected-like result for module boundaries (std::expected is C++23; this is the subset
/// we need). Exceptions stay inside configuration loading and start-up.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::in_place_index<0>, std::move(value)) {}      // NOLINT implicit
  Result(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}  // NOLINT implicit

  bool ok() const noexcept { return storage_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  /// Precondition: ok().
  T& value() & { return std::get<0>(storage_); }
  const T& value() const& { return std::get<0>(storage_); }
  T&& value() && { return std::get<0>(std::move(storage_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  /// Precondition: !ok().
  const Error& error() const& { return std::get<1>(storage_); }

  template <class U>
  T value_or(U&& fallback) const& {
    return ok() ? value() : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  std::variant<T, Error> storage_;
};

/// Result of an operation that yields nothing but success or an error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT implicit
  bool ok() const noexcept { return ok_; }
  explicit operator bool() const noexcept { return ok_; }
  const Error& error() const& { return error_; }

 private:
  Error error_{};
  bool ok_ = true;
};

using Status = Result<void>;

inline Error make_error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

}  // namespace amr::core
