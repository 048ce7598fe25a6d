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
  // Simbody reports its failures as SimTK::Exception (a std::exception) whose text is a chain of
  // "SimTK Exception thrown at FILE:LINE:" headers, "... apparently because:" and "Error detected by
  // Simbody method NAME(): " prefixes and "(Required condition '...' was not met.)": keep the
  // innermost reason only.
  std::string msg = what;
  const std::string because = "because:";
  if (auto pos = msg.rfind(because); pos != std::string::npos) msg = msg.substr(pos + because.size());
  for (const std::string head : {"SimTK Exception thrown at", "Error detected by Simbody method", "Error detected by "}) {
    for (auto pos = msg.find(head); pos != std::string::npos; pos = msg.find(head)) {
      auto end = msg.find(": ", pos + head.size());  // FILE:LINE: or NAME(): up to the colon and space
      if (auto nl = msg.find('\n', pos); nl != std::string::npos && (end == std::string::npos || nl < end)) end = nl;
      msg.erase(pos, end == std::string::npos ? std::string::npos : end + 1 - pos);
    }
  }
  const std::string cond = "(Required condition", met = "was not met.)";
  for (auto pos = msg.find(cond); pos != std::string::npos; pos = msg.find(cond)) {
    const auto end = msg.find(met, pos);
    msg.erase(pos, end == std::string::npos ? std::string::npos : end + met.size() - pos);
  }
  std::string out;
  for (char c : msg) {
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
    if (!(c == ' ' && (out.empty() || out.back() == ' '))) out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  if (out.empty()) out = "an internal error of the multibody engine";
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
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
    ++i;
    ++digits;
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      ++i;
      ++digits;
    }
  }
  if (digits == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t ed = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      ++i;
      ++ed;
    }
    if (ed == 0) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  const double x = std::strtod(s.c_str(), nullptr);
  if (!std::isfinite(x)) return std::nullopt;
  return x;
}

}  // namespace hstool
