// Result<T>: a value or an Error, returned at every boundary of the Bayesian-network engine.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace coplan::bn {

struct Error {
  std::string message;
  std::string node;  // the node concerned, if known
  int row = -1;      // the CPT row concerned, if known
  std::string file;  // source location, if the error comes from a file
  int line = 0;
  int column = 0;

  // "file:line:col: message" (location parts omitted when unknown).
  std::string describe() const;
};

struct Unit {};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}
  Result(Error error) : data_(std::move(error)) {}

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(data_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(data_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(data_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(data_);
  }

 private:
  std::variant<T, Error> data_;
};

using Status = Result<Unit>;

inline Status ok_status() {
  return Unit{};
}

inline Error make_error(std::string message, std::string node = {}, int row = -1) {
  Error e;
  e.message = std::move(message);
  e.node = std::move(node);
  e.row = row;
  return e;
}

}  // namespace coplan::bn
