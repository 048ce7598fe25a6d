#include "hstool/output.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "hstool/error.hpp"

namespace hstool {

std::string formatNumber(double v, const std::string& what, int sig) {
  if (!std::isfinite(v)) throw AnalysisError("non-finite value (" + fmtNum(v) + ") in output '" + what + "'");
  // Round-off residue (|v| < 1e-13, e.g. 1e-33 N m about a vertical axis) is written as 0 so that
  // outputs do not depend on the last bits of a platform's floating point.
  if (std::abs(v) < 1e-13) v = 0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", sig, v);
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

namespace {

std::string quote(const std::string& s) {
  // JSON string escaping via nlohmann (exact and standard).
  return Json(s).dump();
}

void emit(const OJson& j, std::string& out, int depth, const std::string& path) {
  std::string pad(static_cast<size_t>(depth) * 2, ' ');
  std::string padIn(static_cast<size_t>(depth + 1) * 2, ' ');
  switch (j.type()) {
    case OJson::value_t::object: {
      if (j.empty()) { out += "{}"; return; }
      out += "{\n";
      size_t i = 0;
      for (auto it = j.begin(); it != j.end(); ++it, ++i) {
        out += padIn + quote(it.key()) + ": ";
        emit(it.value(), out, depth + 1, path + "/" + it.key());
        out += i + 1 < j.size() ? ",\n" : "\n";
      }
      out += pad + "}";
      return;
    }
    case OJson::value_t::array: {
      if (j.empty()) { out += "[]"; return; }
      bool scalars = true;
      for (const auto& e : j) scalars = scalars && !e.is_structured();
      if (scalars) {  // numeric vectors on one line
        out += "[";
        for (size_t i = 0; i < j.size(); ++i) {
          if (i) out += ", ";
          emit(j[i], out, depth + 1, path + "/" + std::to_string(i));
        }
        out += "]";
        return;
      }
      out += "[\n";
      for (size_t i = 0; i < j.size(); ++i) {
        out += padIn;
        emit(j[i], out, depth + 1, path + "/" + std::to_string(i));
        out += i + 1 < j.size() ? ",\n" : "\n";
      }
      out += pad + "]";
      return;
    }
    case OJson::value_t::number_float: out += formatNumber(j.get<double>(), path); return;
    case OJson::value_t::number_integer:
    case OJson::value_t::number_unsigned: out += j.dump(); return;
    case OJson::value_t::string: out += quote(j.get<std::string>()); return;
    case OJson::value_t::boolean: out += j.get<bool>() ? "true" : "false"; return;
    case OJson::value_t::null: out += "null"; return;
    default: throw AnalysisError("unexpected JSON value in output '" + path + "'");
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

std::optional<double> parseCsvNumber(const std::string& cell) {
  char* end = nullptr;
  const double x = std::strtod(cell.c_str(), &end);
  while (end && (*end == ' ' || *end == '\r')) ++end;
  if (end == cell.c_str() || *end != '\0' || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::string toJsonArrayElementText(const OJson& e, size_t index) {
  std::string out = "  ";
  emit(e, out, 1, "/" + std::to_string(index));
  return out;
}

TextSink::TextSink(const std::string& path) : path_(path) {
  if (!(path.empty() || path == "-")) {
    file_ = std::make_unique<std::ofstream>(path, std::ios::binary);
    if (!*file_) throw InputError(path, "", "cannot open file for writing");
  }
}
TextSink::~TextSink() = default;
void TextSink::write(const std::string& text) {
  if (!file_) {
    std::cout << text;
    return;
  }
  *file_ << text;
  if (!*file_) throw InputError(path_, "", "write failed");
}
void TextSink::close() {
  if (!file_) {
    std::cout << std::flush;
    return;
  }
  file_->flush();
  if (!*file_) throw InputError(path_, "", "write failed");
  file_.reset();
}

void writeText(const std::string& text, const std::string& path) {
  if (path.empty() || path == "-") {
    std::cout << text << std::flush;
    return;
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot open file for writing");
  f << text;
  if (!f) throw InputError(path, "", "write failed");
}

}  // namespace hstool
