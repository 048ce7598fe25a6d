// Errors and exit codes shared by the library and the CLI.
#pragma once
#include <optional>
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

/// An output could not be written (disk full, closed pipe, no permission): exit 1, naming the file
/// ("<stdout>" for standard output). what() is "FILE: message".
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& file, const std::string& message) : std::runtime_error(file + ": " + message) {}
};

/// Formats a double for messages: shortest form that round-trips, "nan"/"inf" spelled out.
std::string fmtNum(double v);

/// The reason in a library's exception text without its source file, line and method names (a
/// Simbody "SimTK Exception thrown at X.cpp:123: Error detected by ...: <reason>" becomes <reason>),
/// at most 240 characters: what a user may read when an unexpected library error must be reported.
std::string libraryReason(const std::string& what);

/// Reads a number typed by a user (command-line lists, sweep ranges, CSV cells): decimal notation
/// only (an optional sign, digits with an optional fraction, an optional exponent; spaces and a
/// trailing '\r' around it allowed), finite. No hex ("0x10"), "inf", "nan" or trailing text.
std::optional<double> parseNumberText(const std::string& text);

}  // namespace hstool
