#pragma once
// The toolkit's one error hierarchy (GUIDE section 6). Every public function reports bad input or a
// failed computation by throwing one of these, never by returning NaN. Tools turn them into one line on
// stderr and an exit code: InvalidInput/ModelError/FileError exit 2, ComputationError exits 1.

#include <stdexcept>
#include <string>

namespace manip {

/// Base of all toolkit errors; what() is one line naming what was wrong and what was expected.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An argument violates a precondition: not SPD, not symmetric, non-finite, wrong dimensions.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A robot model is unusable: missing or unparsable URDF, unknown link, unsupported joint, bad inertia.
class ModelError : public Error {
 public:
  using Error::Error;
};

/// A file cannot be read or written as specified (formats/README.md): names file, dataset, index.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A computation failed on valid input: no convergence, a singular system that damping cannot cure.
class ComputationError : public Error {
 public:
  using Error::Error;
};

}  // namespace manip
