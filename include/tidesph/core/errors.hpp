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

// `text` as one line: control characters (a newline inside a quoted YAML value, a file name's
// tab) written as escapes, \n, \t, \xNN, so that each error is one line on stderr.
inline std::string one_line(const std::string& text) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else if (u < 0x20 || u == 0x7f)
      out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
    else
      out += c;
  }
  return out;
}

// Bad input: the message names the key (or file) and what was expected.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

// A numerical failure: the message names the particle and the quantity.
class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

// Output that could not be written (disk full, permissions, a file system error): the message
// names the file. The run stops; the last checkpoint is intact.
class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

}  // namespace tidesph
