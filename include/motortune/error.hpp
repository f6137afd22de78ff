// motortune — error types.
//
// Conventions (see README "Errors and exit codes"):
//  * Bad input at a boundary (a file, a command-line value, a JSON field) throws one of the types below
//    with a message a user can act on: it names the file, line and column, or the parameter.
//  * Non-convergence of a numerical method is not an exception: it is a status in the result.
//  * Violated internal invariants (bugs) are assertions.
// The library never prints; the CLI maps these types to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace motortune {

/// Base of every exception motortune throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter value the user supplied is outside its domain (negative τ, ζ·ωn too small for PD, …).
/// The message names the parameter. CLI exit code 2.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A data file (CSV log, model/gains/spec JSON) cannot be read or is malformed.
/// The message names the file and, where it applies, line and column. CLI exit code 1.
class DataError : public Error {
 public:
  using Error::Error;
};

}  // namespace motortune
