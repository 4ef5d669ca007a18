#pragma once
// Preconditions and input errors, one way for the whole library.
//
// Every input problem is reported by throwing InputError (a
// std::invalid_argument) whose message names the field, says what is wrong
// and gives the value:
//
//   TVCBF_THROW_UNLESS(std::isfinite(r) && r > 0, "sphere.radius", "must be finite and > 0, got " + FormatNumber(r));
//
// gives "sphere.radius must be finite and > 0, got -1". The condition is
// evaluated once; the message only when it fails. The io module's errors
// (scenario files, robot files, JSON input) derive from InputError, so a
// caller can catch every kind of bad input with one handler.

#include <stdexcept>
#include <string>
#include <string_view>

namespace tvcbf {

/// A problem with input (a parameter, a file, a field). what() is the whole
/// message: "<field> <what is wrong>, got <value>".
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// "<field> <what>" (or either alone when the other is empty).
std::string InputErrorMessage(std::string_view field, std::string_view what);

/// Throws Error("<field> <what>"): InputError, or one of the io module's
/// errors derived from it (io/errors.h).
template <class Error = InputError>
[[noreturn]] void ThrowInputError(std::string_view field, std::string_view what) {
  throw Error(InputErrorMessage(field, what));
}

}  // namespace tvcbf

/// Throws tvcbf::InputError("<field> <what>") unless `condition` holds.
#define TVCBF_THROW_UNLESS(condition, field, what)          \
  do {                                                      \
    if (!(condition)) ::tvcbf::ThrowInputError((field), (what)); \
  } while (false)
