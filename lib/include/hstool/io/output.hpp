// The one output module: JSON summaries (stable key order, fixed significant digits), CSV tables.
#pragma once
#include <cstdio>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hstool/model/json_reader.hpp"

namespace hstool {

/// Significant digits of every number hs-tool writes.
inline constexpr int kSignificantDigits = 10;

/// Formats a finite number with `sig` significant digits ("%.10g"), -0 as 0.
/// A non-finite value is an AnalysisError naming `what` (never a NaN in an output).
std::string formatNumber(double v, const std::string& what = "value", int sig = kSignificantDigits);
/// The shortest form that reads back as the same double (input echoes: sweep values), -0 as 0.
std::string formatExact(double v, const std::string& what = "value");

/// Serializes an ordered JSON value: keys in insertion order, 2-space indent, numbers via
/// formatNumber; inside a numeric array or matrix, |x| < 1e-13 times the array's largest |x| is
/// round-off residue and written as 0; numbers under a key "sweep" (echoes of the input) exactly.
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
/// A CSV cell as a finite decimal number (parseNumberText: spaces and '\r' around it allowed; no hex,
/// inf or nan); nullopt when it is not one.
std::optional<double> parseCsvNumber(const std::string& cell);

/// Limits of CSV inputs (docs/formats.md, "Limits").
inline constexpr size_t kMaxCsvFileBytes = size_t{256} << 20;  // 256 MiB
inline constexpr size_t kMaxCsvRows = 1000000;

/// A CSV input read a line at a time (nothing but the current line is held): the header row first
/// (a UTF-8 byte-order mark dropped, cells trimmed), then the data rows (blank lines skipped). Every
/// error is an InputError "FILE: line N: ..." — a directory, an unreadable or empty file, more than
/// max_bytes or max_rows, a row with the wrong number of cells, a cell that is not a number.
class CsvReader {
 public:
  /// `expected` describes the header for the empty-file message (e.g. "t_s,q_<joint>,...").
  CsvReader(const std::string& path, const std::string& expected, size_t max_rows = kMaxCsvRows, size_t max_bytes = kMaxCsvFileBytes);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;
  const std::vector<std::string>& header() const { return header_; }
  /// The next data row (as many cells as the header); false at the end of the file.
  bool next(std::vector<std::string>& cells);
  /// The 1-based line number of the row last read (1 for the header).
  int line() const { return line_; }
  /// Cell `col` of a row as a finite decimal number, else an InputError naming line and column.
  double number(const std::vector<std::string>& cells, size_t col) const;
  [[noreturn]] void fail(const std::string& message) const;  ///< "FILE: line N: message"
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  std::vector<std::string> header_;
  int line_ = 0;
  size_t rows_ = 0, bytes_ = 0, max_rows_, max_bytes_;
};

/// An optional number as JSON (null when absent) or as a CSV cell (empty when absent).
OJson optJson(const std::optional<double>& v);
Table::Cell optCell(const std::optional<double>& v);

/// Writes text to a file, or to stdout when path is "" or "-" (flushed and checked). A file is
/// written to a temporary file beside it and renamed over it only when every byte was written, so a
/// failed run never leaves a truncated or partial FILE (nor truncates an input that is also the
/// output); a target that exists and is not a regular file (/dev/null, a FIFO) is written directly.
/// OutputError (exit 1) naming the file when the write fails.
void writeText(const std::string& text, const std::string& path);

/// One element of a JSON array as toJsonText writes it inside the array (indented, no separator):
/// "[\n" + e0 + ",\n" + e1 + "\n]\n" equals toJsonText of the array. For streamed output.
std::string toJsonArrayElementText(const OJson& e, size_t index);
/// The same for an element of an array nested `depth` levels deep (1: a top-level array; 2: an
/// array that is a member of the top-level object), indented as toJsonText would.
std::string toJsonElementText(const OJson& e, int depth, const std::string& path);

/// Output written piece by piece (stdout for "" or "-"), so long sweeps stream their rows. A file
/// is written as writeText does (temporary file, renamed by close()); if close() is never reached
/// (an exception), the temporary file is removed and FILE is left as it was.
class TextSink {
 public:
  explicit TextSink(const std::string& path);
  ~TextSink();
  TextSink(const TextSink&) = delete;
  TextSink& operator=(const TextSink&) = delete;
  void write(const std::string& text);
  void close();  ///< flushes (and renames); OutputError when a write failed

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool direct_ = false;  ///< writing the target itself (not a regular file)
};

}  // namespace hstool
