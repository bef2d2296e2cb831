// SPDX-License-Identifier: AGPL-3.0-or-later
// Typed errors shared by every TetDrill module (core has no dependencies, so they live here).
#pragma once
#include <stdexcept>
#include <string>

namespace tetdrill {

/// Base of every error TetDrill throws across a module boundary; what() is one line.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input that cannot be used (a file, a parameter, a device): the CLI exits with code 2.
/// The message names the file (or option) and the problem, e.g. "path.csv:3: x is not a number".
class InputError : public Error {
 public:
  using Error::Error;
};

/// A third-party component failed on valid-looking input (TetGen, ITK, a device): exit code 3.
class ProcessingError : public Error {
 public:
  using Error::Error;
};

}  // namespace tetdrill
