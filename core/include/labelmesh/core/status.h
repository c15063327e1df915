// Status and StatusOr<T>: how library functions report expected failures.
// Library code never prints or exits; only main() turns a Status into an exit code.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace labelmesh {

enum class StatusCode {
  kOk = 0,
  kInvalidInput,      // the input file or data is not acceptable (bad labels, 2D, ...)
  kIoError,           // a file could not be read or written
  kValidationFailed,  // a surface failed validation and could not be repaired
  kTetgenFailed,      // TetGen refused the surface or failed
  kInvalidArgument,   // an option value is out of range
  kInternal,          // a bug
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidInput(std::string m) { return {StatusCode::kInvalidInput, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// Either a value or a non-ok Status.
template <class T>
class StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design
  StatusOr(T value) : value_(std::move(value)) {}           // NOLINT: implicit by design
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace labelmesh

#define LABELMESH_CONCAT_INNER_(a, b) a##b
#define LABELMESH_CONCAT_(a, b) LABELMESH_CONCAT_INNER_(a, b)

// Returns from the calling function if `expr` (a Status) is not ok.
#define LABELMESH_RETURN_IF_ERROR(expr)                  \
  do {                                                   \
    ::labelmesh::Status labelmesh_status_ = (expr);      \
    if (!labelmesh_status_.ok()) return labelmesh_status_; \
  } while (0)

// `LABELMESH_ASSIGN_OR_RETURN(auto x, f());` assigns the value or returns the error.
#define LABELMESH_ASSIGN_OR_RETURN(lhs, expr) \
  LABELMESH_ASSIGN_OR_RETURN_IMPL_(LABELMESH_CONCAT_(labelmesh_so_, __LINE__), lhs, expr)
#define LABELMESH_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                     \
  if (!tmp.ok()) return tmp.status();                    \
  lhs = std::move(tmp).value()
