#include "pkbarrier/api/errors.h"

namespace pkbarrier::api {

NonFiniteNumberError::NonFiniteNumberError(const std::string& pointer)
    : InternalError("internal error: a non-finite number would be written at '" + pointer +
                    "' (JSON has no NaN/Inf; this is a bug)"),
      pointer_(pointer) {}

}  // namespace pkbarrier::api
