// Errors and exit codes shared by the library and the CLI.
#pragma once
#include <stdexcept>
#include <string>

namespace hstool {

/// Process exit codes (docs/architecture.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitAnalysisFailed = 1,
  kExitUsage = 2,
  kExitInvalidInput = 3,
  kExitLimitExceeded = 4,
};

/// Invalid input: names the file, the JSON pointer and what was expected.
/// what() is "FILE: /json/pointer: message" (pointer omitted when empty).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string pointer, std::string message);
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, pointer_, message_;
};

/// An analysis could not produce a result (integrator failure, infeasible plan, non-finite value).
class AnalysisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Formats a double for messages: shortest form that round-trips, "nan"/"inf" spelled out.
std::string fmtNum(double v);

}  // namespace hstool
