// The one error type for a results file that is missing, unreadable or malformed. The
// message starts with the file's path (and line, or key) so the user can find the fault.
#pragma once

#include <stdexcept>

namespace fasp::results {

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace fasp::results
