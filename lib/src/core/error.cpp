#include "hstool/core/error.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hstool {

namespace {
std::string compose(const std::string& file, const std::string& pointer, const std::string& message) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!pointer.empty()) s += pointer + ": ";
  return s + message;
}
}  // namespace

InputError::InputError(std::string file, std::string pointer, std::string message)
    : std::runtime_error(compose(file, pointer, message)),
      file_(std::move(file)),
      pointer_(std::move(pointer)),
      message_(std::move(message)) {}

std::string fmtNum(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int prec = 6; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string libraryReason(const std::string& what) {
  std::string out;
  std::istringstream in(what);
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    line = line.substr(b);
    if (line.rfind("SimTK Exception thrown at", 0) == 0 || line.rfind("(Required condition", 0) == 0) continue;
    const auto e = line.find("Error detected by ");
    if (e != std::string::npos) {
      const auto colon = line.find(": ", e);
      line = colon == std::string::npos ? "" : line.substr(colon + 2);
    }
    if (!line.empty()) out += (out.empty() ? "" : " ") + line;
  }
  if (out.empty()) out = "the simulation library reported an error";
  if (out.size() > 240) out = out.substr(0, 237) + "...";
  return out;
}

std::optional<double> parseNumberText(const std::string& text) {
  size_t a = 0, b = text.size();
  while (a < b && text[a] == ' ') ++a;
  while (b > a && (text[b - 1] == ' ' || text[b - 1] == '\r')) --b;
  const std::string s = text.substr(a, b - a);
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') { ++i; ++digits; }
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') { ++i; ++digits; }
  }
  if (digits == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t ed = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') { ++i; ++ed; }
    if (ed == 0) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  const double x = std::strtod(s.c_str(), nullptr);
  if (!std::isfinite(x)) return std::nullopt;
  return x;
}

}  // namespace hstool
