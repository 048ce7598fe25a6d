// The one output module: JSON summaries (stable key order, fixed significant digits), CSV tables.
#pragma once
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/json_reader.hpp"

namespace hstool {

/// Significant digits of every number hs-tool writes.
inline constexpr int kSignificantDigits = 10;

/// Formats a finite number with `sig` significant digits ("%.10g"), -0 as 0.
/// A non-finite value is an AnalysisError naming `what` (never a NaN in an output).
std::string formatNumber(double v, const std::string& what = "value", int sig = kSignificantDigits);

/// Serializes an ordered JSON value: keys in insertion order, numbers via formatNumber, 2-space indent.
std::string toJsonText(const OJson& j);

/// Helpers to put Eigen objects into JSON (row-major nested arrays).
OJson toJson(const Eigen::VectorXd& v);
OJson toJson(const Eigen::MatrixXd& M);

/// A CSV table: header names carry units (peak_force_N); cells are numbers or strings.
struct Table {
  struct Cell {
    Cell(double v) : is_number(true), number(v) {}
    Cell(std::string s) : is_number(false), text(std::move(s)) {}
    Cell(const char* s) : is_number(false), text(s) {}
    bool is_number;
    double number = 0;
    std::string text;
  };
  std::vector<std::string> header;
  std::vector<std::vector<Cell>> rows;
};
std::string toCsvText(const Table& t, bool with_header = true);

/// Reading CSV inputs (trajectories, force profiles): one line split at commas (no quoting), with
/// trailing '\r' and spaces trimmed from every cell when `trim` (header rows).
std::vector<std::string> splitCsvLine(const std::string& line, bool trim);
/// A CSV cell as a finite number (trailing spaces and '\r' allowed); nullopt when it is not one.
std::optional<double> parseCsvNumber(const std::string& cell);

/// An optional number as JSON (null when absent) or as a CSV cell (empty when absent).
OJson optJson(const std::optional<double>& v);
Table::Cell optCell(const std::optional<double>& v);

/// Writes text to a file, or to stdout when path is "" or "-". InputError when the file cannot be written.
void writeText(const std::string& text, const std::string& path);

/// One element of a JSON array as toJsonText writes it inside the array (indented, no separator):
/// "[\n" + e0 + ",\n" + e1 + "\n]\n" equals toJsonText of the array. For streamed output.
std::string toJsonArrayElementText(const OJson& e, size_t index);

/// Output written piece by piece (stdout for "" or "-"), so long sweeps stream their rows.
class TextSink {
 public:
  explicit TextSink(const std::string& path);
  ~TextSink();
  TextSink(const TextSink&) = delete;
  TextSink& operator=(const TextSink&) = delete;
  void write(const std::string& text);
  void close();  ///< flushes; InputError when the write failed

 private:
  std::string path_;
  std::unique_ptr<std::ofstream> file_;
};

}  // namespace hstool
