#pragma once
// The failures a user must be able to tell apart by exit status.

#include <stdexcept>
#include <string>

namespace tidesph {

enum ExitStatus : int {
  exit_ok = 0,
  exit_internal = 1,
  exit_bad_input = 2,  // scene file, key, value or command line
  exit_numerical = 3,  // NaN, runaway, or dt under its floor
  exit_io = 4,         // an output file could not be written
};

// Bad input: the message names the key (or file) and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical failure: the message names the particle and the quantity.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Output that could not be written (disk full, permissions, a file system error): the message
// names the file. The run stops; the last checkpoint is intact.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tidesph
