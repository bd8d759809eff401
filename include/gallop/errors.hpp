#pragma once
// Typed errors the numerics throw; the CLI turns them into one line and exit code 2.
#include <stdexcept>
#include <string>

namespace gallop {

// Bad user input: a design key, a study file, an option. `culprit` names what is wrong
// (a key such as "stator.length", a file path, an option such as "--impacts").
class InputError : public std::runtime_error {
 public:
  InputError(std::string culprit, const std::string& reason)
      : std::runtime_error(culprit + ": " + reason), culprit_(std::move(culprit)) {}
  const std::string& culprit() const noexcept { return culprit_; }

 private:
  std::string culprit_;
};

// A computation that cannot proceed (singular system, no convergence).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gallop
