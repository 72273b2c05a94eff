#pragma once
// Errors and exit codes shared by every program.
//
// Exit codes (documented in docs/tools.md):
//   0  success
//   2  usage: bad command line (unknown option, missing argument)
//   3  bad input: a file or scene that is missing, unreadable or invalid
//   4  numerical failure: the computation could not go on (e.g. a tangled element)
//   5  output: the output could not be written (exists without --force, disk full)
//   70 internal error: a bug; please report it
#include <stdexcept>
#include <string>

namespace frag {

enum class ExitCode : int {
  ok = 0,
  usage = 2,
  bad_input = 3,
  numerical = 4,
  output = 5,
  internal = 70,
};

// An error that ends a program with a documented exit code. The message names
// the file, the dataset or field, and what was expected.
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// Shorthands for the common kinds.
inline Error usage_error(const std::string& m) { return Error(ExitCode::usage, m); }
inline Error input_error(const std::string& m) { return Error(ExitCode::bad_input, m); }
inline Error numerical_error(const std::string& m) { return Error(ExitCode::numerical, m); }
inline Error output_error(const std::string& m) { return Error(ExitCode::output, m); }

}  // namespace frag
