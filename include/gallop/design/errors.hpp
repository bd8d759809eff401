#pragma once
// Typed errors the numerics throw; the CLI turns them into one line and exit code 2.
#include <stdexcept>
#include <string>

namespace gallop {

// Bad user input: a design key, a study file, an option. `culprit` names what is wrong
// (a key such as "stator.length", a file path, an option such as "--impacts"); `reason`
// says why. Both are kept raw, so a caller re-raising the error at a file and line takes
// reason() rather than cutting the (escaped) message.
class InputError : public std::runtime_error {
 public:
  InputError(std::string culprit, std::string reason)
      : std::runtime_error(printable(culprit) + ": " + printable(reason)),
        culprit_(std::move(culprit)),
        reason_(std::move(reason)) {}
  const std::string& culprit() const noexcept { return culprit_; }
  const std::string& reason() const noexcept { return reason_; }

  // The message is one line of text whatever the input held: control bytes (a newline,
  // a NUL inside a --set value) are written as \xNN.
  static std::string printable(const std::string& text) {
    static const char hex[] = "0123456789abcdef";
    std::string out;
    out.reserve(text.size());
    for (unsigned char c : text) {
      if (c < 0x20 || c == 0x7f) {
        out += "\\x";
        out += hex[c >> 4];
        out += hex[c & 15];
      } else {
        out += static_cast<char>(c);
      }
    }
    return out;
  }

 private:
  std::string culprit_;
  std::string reason_;
};

// A computation that cannot proceed (singular system, no convergence).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A computation stopped because its caller asked (SimulateOptions::cancel, a sweep's stop
// signal): no result, and not a failure of the input.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace gallop
