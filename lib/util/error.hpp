// The exceptions bbfem throws, one hierarchy so that a caller can tell what
// it can fix (its input), what failed to converge (a solver, with its
// counters in the message), and what an integrator answers by itself with a
// smaller step (a state at which the equations cannot be evaluated).
#pragma once

#include <stdexcept>
#include <string>

namespace bbfem {

/// Every error bbfem throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input a caller can fix: a file, a scene key, a parameter, a mesh. The
/// message is one line and names the place (`<file>:<line>: ...`,
/// `<source>: <key>: ...`, or the C++ argument); source(), line() and key()
/// hold the parts that are known (empty or 0 otherwise).
class InputError : public Error {
 public:
  explicit InputError(const std::string& message, std::string source = {}, int line = 0, std::string key = {})
      : Error(message), source_(std::move(source)), key_(std::move(key)), line_(line) {}
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string source_, key_;
  int line_ = 0;
};

/// A solver that gave up: a linear solve (singular matrix), a Newton
/// iteration that did not converge, an integrator that failed. The message
/// names the solver and carries its counters.
class SolverError : public Error {
 public:
  using Error::Error;
};

/// A state at which the equations cannot be evaluated (a non-finite entry,
/// more inverted elements than allowed). Adaptive integrators answer it
/// with a smaller step; fixed-step methods report it as a failure.
class StateError : public Error {
 public:
  using Error::Error;
};

}  // namespace bbfem
