#include "hstool/io/output.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "hstool/core/error.hpp"

namespace hstool {

std::string formatNumber(double v, const std::string& what, int sig) {
  if (!std::isfinite(v)) throw AnalysisError("non-finite value (" + fmtNum(v) + ") in output '" + what + "'");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", sig, v);
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

std::string formatExact(double v, const std::string& what) {
  if (!std::isfinite(v)) throw AnalysisError("non-finite value (" + fmtNum(v) + ") in output '" + what + "'");
  std::string s = fmtNum(v);
  return s == "-0" ? "0" : s;
}

namespace {

std::string quote(const std::string& s) {
  // JSON string escaping via nlohmann (exact and standard).
  return Json(s).dump();
}

/// Largest |x| over the numbers of a numeric array (or array of numeric arrays: a matrix); -1 when
/// the array holds anything else.
double numericScale(const OJson& j) {
  double m = 0;
  for (const auto& e : j) {
    if (e.is_number())
      m = std::max(m, std::abs(e.get<double>()));
    else if (e.is_array()) {
      for (const auto& x : e) {
        if (!x.is_number()) return -1;
        m = std::max(m, std::abs(x.get<double>()));
      }
    } else {
      return -1;
    }
  }
  return m;
}

/// How a number is written: `exact` (input echoes such as the sweep values: shortest round-trip
/// form), else kSignificantDigits; inside a numeric array or matrix, round-off residue relative to the
/// array's largest entry (|x| < kResidue * max|x|, e.g. 1e-33 N m about a vertical axis beside
/// 10 N m) is written as 0, so outputs do not depend on the last bits of a platform's arithmetic.
struct NumberStyle {
  bool exact = false;
  double scale = -1;  ///< the enclosing numeric array's max |x| (-1: not in one)
};
constexpr double kResidue = 1e-13;

void emit(const OJson& j, std::string& out, int depth, const std::string& path, NumberStyle st = {}) {
  std::string pad(static_cast<size_t>(depth) * 2, ' ');
  std::string padIn(static_cast<size_t>(depth + 1) * 2, ' ');
  switch (j.type()) {
    case OJson::value_t::object: {
      if (j.empty()) {
        out += "{}";
        return;
      }
      out += "{\n";
      size_t i = 0;
      for (auto it = j.begin(); it != j.end(); ++it, ++i) {
        out += padIn + quote(it.key()) + ": ";
        NumberStyle cs;
        cs.exact = st.exact || it.key() == "sweep";
        emit(it.value(), out, depth + 1, path + "/" + it.key(), cs);
        out += i + 1 < j.size() ? ",\n" : "\n";
      }
      out += pad + "}";
      return;
    }
    case OJson::value_t::array: {
      if (j.empty()) {
        out += "[]";
        return;
      }
      NumberStyle cs = st;
      if (cs.scale < 0) cs.scale = numericScale(j);  // a matrix's rows share the matrix's scale
      bool scalars = true;
      for (const auto& e : j) scalars = scalars && !e.is_structured();
      if (scalars) {  // numeric vectors on one line
        out += "[";
        for (size_t i = 0; i < j.size(); ++i) {
          if (i) out += ", ";
          emit(j[i], out, depth + 1, path + "/" + std::to_string(i), cs);
        }
        out += "]";
        return;
      }
      out += "[\n";
      for (size_t i = 0; i < j.size(); ++i) {
        out += padIn;
        emit(j[i], out, depth + 1, path + "/" + std::to_string(i), cs);
        out += i + 1 < j.size() ? ",\n" : "\n";
      }
      out += pad + "]";
      return;
    }
    case OJson::value_t::number_float: {
      double v = j.get<double>();
      if (st.exact) {
        out += formatExact(v, path);
        return;
      }
      if (st.scale > 0 && std::abs(v) < kResidue * st.scale) v = 0;
      out += formatNumber(v, path);
      return;
    }
    case OJson::value_t::number_integer:
    case OJson::value_t::number_unsigned:
      out += j.dump();
      return;
    case OJson::value_t::string:
      out += quote(j.get<std::string>());
      return;
    case OJson::value_t::boolean:
      out += j.get<bool>() ? "true" : "false";
      return;
    case OJson::value_t::null:
      out += "null";
      return;
    default:
      throw AnalysisError("unexpected JSON value in output '" + path + "'");
  }
}

std::string csvCell(const Table::Cell& c, const std::string& col) {
  if (c.is_number) return formatNumber(c.number, col);
  const std::string& s = c.text;
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

}  // namespace

std::string toJsonText(const OJson& j) {
  std::string out;
  emit(j, out, 0, "");
  return out + "\n";
}

OJson toJson(const Eigen::VectorXd& v) {
  OJson a = OJson::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

OJson toJson(const Eigen::MatrixXd& M) {
  OJson a = OJson::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(toJson(Eigen::VectorXd(M.row(i).transpose())));
  return a;
}

std::string toCsvText(const Table& t, bool with_header) {
  std::string out;
  if (with_header) {
    for (size_t i = 0; i < t.header.size(); ++i) out += (i ? "," : "") + t.header[i];
    out += "\n";
  }
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + csvCell(row[i], i < t.header.size() ? t.header[i] : "?");
    out += "\n";
  }
  return out;
}

OJson optJson(const std::optional<double>& v) { return v ? OJson(*v) : OJson(nullptr); }
Table::Cell optCell(const std::optional<double>& v) { return v ? Table::Cell(*v) : Table::Cell(""); }

std::vector<std::string> splitCsvLine(const std::string& line, bool trim) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) {
    if (trim)
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
    cells.push_back(c);
  }
  return cells;
}

std::optional<double> parseCsvNumber(const std::string& cell) { return parseNumberText(cell); }

namespace {
/// std::getline with a bound: a "line" of /dev/zero must not grow until memory runs out.
bool boundedGetline(std::istream& in, std::string& out, size_t max_len, bool& too_long) {
  out.clear();
  too_long = false;
  std::streambuf* sb = in.rdbuf();
  bool any = false;
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') return true;
    out.push_back(static_cast<char>(c));
    if (out.size() > max_len) {
      too_long = true;
      return true;
    }
  }
}
constexpr size_t kMaxCsvLine = size_t{1} << 20;  // 1 MiB
}  // namespace

CsvReader::CsvReader(const std::string& path, const std::string& expected, size_t max_rows, size_t max_bytes)
    : path_(path), max_rows_(max_rows), max_bytes_(max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "is a directory; expected a CSV file with a header " + expected);
  in_ = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in_) throw InputError(path, "", "cannot open file for reading");
  std::string l;
  bool too_long = false;
  if (!boundedGetline(*in_, l, kMaxCsvLine, too_long)) throw InputError(path, "", "empty file; expected a header row " + expected);
  line_ = 1;
  if (too_long) fail("longer than 1 MiB (hs-tool's limit for a CSV line); expected a header row " + expected);
  bytes_ = l.size() + 1;
  if (bytes_ > max_bytes_) fail("the header line is longer than the file limit");
  if (l.compare(0, 3, "\xEF\xBB\xBF") == 0) l.erase(0, 3);  // a UTF-8 byte-order mark (spreadsheet exports)
  header_ = splitCsvLine(l, /*trim=*/true);
  if (header_.empty() || (header_.size() == 1 && header_[0].empty())) fail("empty header; expected " + expected);
}

CsvReader::~CsvReader() = default;

void CsvReader::fail(const std::string& message) const { throw InputError(path_, "", "line " + std::to_string(line_) + ": " + message); }

bool CsvReader::next(std::vector<std::string>& cells) {
  std::string l;
  bool too_long = false;
  while (boundedGetline(*in_, l, kMaxCsvLine, too_long)) {
    ++line_;
    if (too_long) fail("longer than 1 MiB (hs-tool's limit for a CSV line)");
    bytes_ += l.size() + 1;
    if (bytes_ > max_bytes_)
      throw InputError(path_, "",
                       "larger than " + std::to_string(max_bytes_ >> 20) + " MiB, hs-tool's limit for a CSV input (docs/formats.md)");
    if (l.find_first_not_of(" \r") == std::string::npos) continue;
    if (++rows_ > max_rows_)
      fail("more than " + std::to_string(max_rows_) + " data rows, hs-tool's limit for this input (docs/formats.md)");
    cells = splitCsvLine(l, /*trim=*/false);
    if (!l.empty() && l.back() == ',') cells.emplace_back();  // a trailing comma is an empty last cell
    if (cells.size() != header_.size()) fail("expected " + std::to_string(header_.size()) + " values, got " + std::to_string(cells.size()));
    return true;
  }
  if (in_->bad()) fail("read failed");
  return false;
}

double CsvReader::number(const std::vector<std::string>& cells, size_t col) const {
  auto x = parseCsvNumber(cells.at(col));
  if (!x) fail("column " + header_.at(col) + ": '" + cells[col] + "' is not a finite decimal number");
  return *x;
}

std::string toJsonArrayElementText(const OJson& e, size_t index) { return toJsonElementText(e, 1, "/" + std::to_string(index)); }

std::string toJsonElementText(const OJson& e, int depth, const std::string& path) {
  std::string out(static_cast<size_t>(depth) * 2, ' ');
  emit(e, out, depth, path);
  return out;
}

namespace {
std::string errnoText(int e) { return std::strerror(e); }

void checkStdout() {
  errno = 0;
  std::cout.flush();
  if (!std::cout) throw OutputError("<stdout>", "write failed" + std::string(errno ? ": " + errnoText(errno) : ""));
}
}  // namespace

TextSink::TextSink(const std::string& path) : path_(path) {
  if (path.empty() || path == "-") return;
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) throw OutputError(path, "is a directory; expected a file to write");
  if (exists && !S_ISREG(st.st_mode)) {  // a device or FIFO: write it directly (never rename over it)
    direct_ = true;
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw OutputError(path, "cannot open for writing: " + errnoText(errno));
    return;
  }
  std::string dir = std::filesystem::path(path).parent_path().string();
  std::string base = std::filesystem::path(path).filename().string();
  tmp_ = (dir.empty() ? std::string() : dir + "/") + "." + base + ".hs-tool-XXXXXX";
  std::vector<char> name(tmp_.begin(), tmp_.end());
  name.push_back('\0');
  int fd = ::mkstemp(name.data());
  if (fd < 0)
    throw OutputError(path,
                      "cannot create a temporary file beside it (outputs are written there and renamed on success): " + errnoText(errno));
  tmp_ = name.data();
  // mkstemp makes the file 0600: give it the mode a plain open would (the old file's, or 0666 & ~umask)
  mode_t mode;
  if (exists) {
    mode = st.st_mode & 07777;
  } else {
    mode_t um = ::umask(0);
    ::umask(um);
    mode = 0666 & ~um;
  }
  (void)::fchmod(fd, mode);
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    ::unlink(tmp_.c_str());
    throw OutputError(path, "cannot open for writing: " + errnoText(errno));
  }
}

TextSink::~TextSink() {
  if (file_) {
    std::fclose(file_);
    if (!direct_) ::unlink(tmp_.c_str());
  }
}

void TextSink::write(const std::string& text) {
  if (!file_) {
    if (!path_.empty() && path_ != "-") throw OutputError(path_, "write after close");
    errno = 0;
    std::cout << text;
    if (!std::cout) throw OutputError("<stdout>", "write failed" + std::string(errno ? ": " + errnoText(errno) : ""));
    return;
  }
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) throw OutputError(path_, "write failed: " + errnoText(errno));
}

void TextSink::close() {
  if (path_.empty() || path_ == "-") {
    checkStdout();
    return;
  }
  if (!file_) return;
  std::FILE* f = file_;
  file_ = nullptr;
  const bool ok = std::fflush(f) == 0 && !std::ferror(f);
  const int e = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    if (!direct_) ::unlink(tmp_.c_str());
    throw OutputError(path_, "write failed: " + errnoText(ok ? errno : e));
  }
  if (!direct_ && std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int re = errno;
    ::unlink(tmp_.c_str());
    throw OutputError(path_, "cannot replace the file: " + errnoText(re));
  }
}

void writeText(const std::string& text, const std::string& path) {
  TextSink sink(path);
  sink.write(text);
  sink.close();
}

}  // namespace hstool
