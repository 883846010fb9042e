// a2b's error types. Every failure a user can cause is one of these, with a
// message that names the file, option, tensor or bone, what was found and what
// was expected (DESIGN.md, "Errors"). `assert` is kept for internal invariants.
#pragma once

#include <stdexcept>
#include <string>

namespace a2b {

// Base of everything a2b throws on purpose. The CLI prints what() and exits 1;
// _a2b maps it to a2b.Error (a RuntimeError).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bad file, a bad option or a bad array from the caller. _a2b maps it to
// a2b.InvalidInput, a subclass of ValueError.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

// A model file that is truncated, has wrong shapes or an unknown version.
class ModelFormatError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

// A rig or bone map that lacks what a bake needs.
class RigError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

}  // namespace a2b
