// Exceptions of the api layer. Bad *input* is never an exception here: it is a list of
// Violations (violation.h). These are for bugs and broken invariants only.
#ifndef PKBARRIER_API_ERRORS_H_
#define PKBARRIER_API_ERRORS_H_

#include <stdexcept>
#include <string>

namespace pkbarrier::api {

// An internal error: a bug in pkbarrier, not in the request. Thrown by RunAnalysis when
// core rejects arguments that validation accepted (core's std::invalid_argument is
// caught and rethrown as this), and by the JSON writers when a non-finite number would
// be serialised. Callers map it to "internal error" (CLI exit 3, HTTP 500) and must not
// show it as the client's fault. what() is safe to log; it contains no request body.
class InternalError : public std::runtime_error {
 public:
  explicit InternalError(const std::string& what) : std::runtime_error(what) {}
};

// A non-finite double was about to be written into a JSON document (nlohmann would
// silently write it as null). `pointer` is the JSON Pointer of the offending value.
class NonFiniteNumberError : public InternalError {
 public:
  explicit NonFiniteNumberError(const std::string& pointer);
  const std::string& pointer() const { return pointer_; }

 private:
  std::string pointer_;
};

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_ERRORS_H_
