#pragma once
// The project's one error type. Messages name the method and the offending value,
// e.g. "GridSpec::cell(...) : point (99.0, 0.0) outside the grid".
#include <stdexcept>
#include <string>

namespace ogm::core {

/// Thrown for bad input and failed operations; the app turns it into one line on
/// stderr and exit code 2 (user error).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace ogm::core
