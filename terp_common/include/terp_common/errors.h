// The exceptions both cores throw at configuration time. At run time the cores report bad data
// with a status, never an exception (see each core's compute()).
#pragma once

#include <stdexcept>

namespace terp_common {

/// Thrown for an unknown parameter key, a value of the wrong type or a value out of range. The
/// message always names the parameter and the offending value.
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown when a model file (attention model, velocity policy) cannot be used; the message names
/// the file and the input/output shapes it must have.
class ModelLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace terp_common
