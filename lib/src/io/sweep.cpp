#include "hstool/io/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"

namespace hstool {

namespace {
bool toNumber(const std::string& s, double& v) {
  auto x = parseNumberText(s);
  if (x) v = *x;
  return x.has_value();
}

/// A decimal number written as text: value = mantissa * 10^exponent exactly (at most 18 digits).
struct Decimal {
  __int128 m = 0;
  int e = 0;
};
std::optional<Decimal> toDecimal(const std::string& s) {
  size_t i = 0;
  bool neg = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) neg = s[i++] == '-';
  __int128 m = 0;
  int digits = 0, e = 0;
  bool any = false, point = false;
  for (; i < s.size(); ++i) {
    char c = s[i];
    if (c == '.' && !point) {
      point = true;
      continue;
    }
    if (c < '0' || c > '9') break;
    any = true;
    if (m == 0 && c == '0') {
      if (point) --e;
      continue;
    }  // leading zeros carry no digits
    if (++digits > 18) return std::nullopt;
    m = m * 10 + (c - '0');
    if (point) --e;
  }
  if (!any) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    if (i >= s.size()) return std::nullopt;
    int x = 0;
    for (; i < s.size(); ++i) {
      if (s[i] < '0' || s[i] > '9' || x > 400) return std::nullopt;
      x = x * 10 + (s[i] - '0');
    }
    e += eneg ? -x : x;
  }
  if (i != s.size()) return std::nullopt;
  return Decimal{neg ? -m : m, e};
}

/// m * 10^e written exactly, plainly where that is short ("0.3", "1000000000000005"), else with an
/// exponent ("12e40").
std::string decimalText(__int128 m, int e) {
  if (m == 0) return "0";
  std::string sign = m < 0 ? "-" : "";
  if (m < 0) m = -m;
  std::string d;
  for (__int128 x = m; x > 0; x /= 10) d.insert(d.begin(), static_cast<char>('0' + static_cast<int>(x % 10)));
  while (e < 0 && d.size() > 1 && d.back() == '0') {
    d.pop_back();
    ++e;
  }  // 1.50 -> 1.5
  if (e < 0 && d.back() == '0' && d.size() == 1) return "0";
  if (e >= 0) {
    if (d.size() + static_cast<size_t>(e) <= 21) return sign + d + std::string(static_cast<size_t>(e), '0');
    return sign + d + "e" + std::to_string(e);
  }
  const size_t frac = static_cast<size_t>(-e);
  if (frac > 24) return sign + d + "e" + std::to_string(e);
  if (d.size() > frac) return sign + d.substr(0, d.size() - frac) + "." + d.substr(d.size() - frac);
  return sign + "0." + std::string(frac - d.size(), '0') + d;
}

/// The values of FROM:TO:STEP as exact decimal texts when all three are short decimals (so 0.1:0.3:0.1
/// gives 0.1, 0.2, 0.3 and 1e15:1e15+5:1 six distinct values); nullopt otherwise.
std::optional<std::vector<std::string>> decimalRange(const std::string& f, const std::string& t, const std::string& st) {
  auto a = toDecimal(f), b = toDecimal(t), c = toDecimal(st);
  if (!a || !b || !c) return std::nullopt;
  const int E = std::min({a->e, b->e, c->e});
  __int128 M[3];
  const Decimal* ds[3] = {&*a, &*b, &*c};
  for (int k = 0; k < 3; ++k) {
    __int128 m = ds[k]->m;
    for (int x = ds[k]->e; x > E; --x) {
      if (m > static_cast<__int128>(1e30) || m < -static_cast<__int128>(1e30)) return std::nullopt;
      m *= 10;
    }
    M[k] = m;
  }
  if (M[2] <= 0 || M[1] < M[0]) return std::nullopt;  // the caller reports these
  const __int128 count = (M[1] - M[0]) / M[2] + 1;
  if (count > 10000000) return std::nullopt;  // the caller's size check reports it
  std::vector<std::string> out;
  for (__int128 i = 0; i < count; ++i) out.push_back(decimalText(M[0] + i * M[2], E));
  return out;
}
}  // namespace

SweepAxis parseSweep(const std::string& text, const std::string& flag) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(flag, "", "expected KEY=FROM:TO:STEP or KEY=A,B,C, got '" + text + "'");
  SweepAxis a;
  a.key = text.substr(0, eq);
  std::string spec = text.substr(eq + 1);
  if (spec.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    std::string p;
    while (std::getline(ss, p, ':')) parts.push_back(p);
    double from, to, step;
    if (parts.size() != 3 || !toNumber(parts[0], from) || !toNumber(parts[1], to) || !toNumber(parts[2], step))
      throw InputError(flag + " " + a.key, "", "expected FROM:TO:STEP with three numbers, got '" + spec + "'");
    if (!(step > 0)) throw InputError(flag + " " + a.key, "", "STEP must be > 0 (got " + fmtNum(step) + ")");
    if (to < from) throw InputError(flag + " " + a.key, "", "empty sweep range: TO (" + fmtNum(to) + ") < FROM (" + fmtNum(from) + ")");
    double count = std::floor((to - from) / step + 1e-9) + 1;
    if (count > 1e7) throw InputError(flag + " " + a.key, "", "more than 10^7 values");
    if (auto exact = decimalRange(parts[0], parts[1], parts[2])) {
      a.values = std::move(*exact);  // decimal arithmetic: 0.1:0.3:0.1 is 0.1, 0.2, 0.3, every digit kept
    } else {
      for (long i = 0; i < static_cast<long>(count); ++i)
        a.values.push_back(fmtNum(from + static_cast<double>(i) * step));  // shortest round-trip form
    }
  } else {
    std::stringstream ss(spec);
    std::string p;
    while (std::getline(ss, p, ',')) {
      if (p.empty()) throw InputError(flag + " " + a.key, "", "empty value in list '" + spec + "'");
      a.values.push_back(p);
    }
  }
  if (a.values.empty()) throw InputError(flag + " " + a.key, "", "empty sweep");
  return a;
}

std::vector<std::vector<Override>> sweepGrid(const std::vector<SweepAxis>& axes) {
  double total = 1;
  for (const auto& a : axes) total *= static_cast<double>(a.values.size());
  if (total > 1e7)
    throw InputError("--sweep", "", "the grid has " + fmtNum(total) + " scenarios; at most 10^7 in one run (use several runs)");
  std::vector<std::vector<Override>> grid{{}};
  for (const auto& a : axes) {
    std::vector<std::vector<Override>> next;
    next.reserve(grid.size() * a.values.size());
    for (const auto& g : grid)
      for (const auto& v : a.values) {
        auto row = g;
        row.push_back({a.key, v});
        next.push_back(std::move(row));
      }
    grid = std::move(next);
  }
  return grid;
}

void checkSweepKeys(const std::vector<SweepAxis>& axes, const std::vector<Override>& sets) {
  std::set<std::string> seen;
  for (const auto& a : axes)
    if (!seen.insert(a.key).second)
      throw InputError("--sweep " + a.key, "", "this key is swept twice; give one --sweep per key (its values as A,B,C or FROM:TO:STEP)");
  for (const auto& s : sets)
    if (seen.count(s.path))
      throw InputError("--set " + s.path, "",
                       "this key is also swept (--sweep " + s.path + "=...): the sweep would override it; give one of them");
}

size_t gridSize(const std::vector<SweepAxis>& axes) {
  double total = 1;
  for (const auto& a : axes) total *= static_cast<double>(a.values.size());
  if (total > 1e9)
    throw InputError("--sweep", "", "the grid has " + fmtNum(total) + " scenarios; at most 10^9 in one grid (split it over several runs)");
  size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  return n;
}

std::vector<Override> gridPoint(const std::vector<SweepAxis>& axes, size_t i) {
  std::vector<Override> p(axes.size());
  for (size_t k = axes.size(); k-- > 0;) {  // the last axis varies fastest
    const size_t n = axes[k].values.size();
    p[k] = {axes[k].key, axes[k].values[i % n]};
    i /= n;
  }
  return p;
}

Shard parseShard(const std::string& text) {
  Shard s;
  auto slash = text.find('/');
  auto num = [&](const std::string& x, int& out) {
    char* end = nullptr;
    long v = std::strtol(x.c_str(), &end, 10);
    if (x.empty() || *end != '\0' || v < 1 || v > 1000000) return false;
    out = static_cast<int>(v);
    return true;
  };
  if (slash == std::string::npos || !num(text.substr(0, slash), s.k) || !num(text.substr(slash + 1), s.n) || s.k > s.n)
    throw InputError("--shard", "", "expected K/N with 1 <= K <= N (e.g. 3/8), got '" + text + "'");
  return s;
}

namespace {
/// The message with every number replaced by '#': the kind of a warning.
std::string warningKind(const std::string& m) {
  std::string k;
  for (size_t i = 0; i < m.size();) {
    const bool starts = std::isdigit(static_cast<unsigned char>(m[i])) ||
                        ((m[i] == '-' || m[i] == '.') && i + 1 < m.size() && std::isdigit(static_cast<unsigned char>(m[i + 1])));
    if (!starts) {
      k += m[i++];
      continue;
    }
    k += '#';
    ++i;
    while (i < m.size() && (std::isdigit(static_cast<unsigned char>(m[i])) || m[i] == '.' || m[i] == 'e' || m[i] == 'E' ||
                            ((m[i] == '-' || m[i] == '+') && (m[i - 1] == 'e' || m[i - 1] == 'E'))))
      ++i;
  }
  return k;
}
}  // namespace

void WarningSummary::add(size_t scenario, const std::string& message) {
  const std::string key = warningKind(message);
  for (auto& k : kinds_)
    if (k.key == key) {
      ++k.count;
      if (k.first_scenarios.size() < 5) k.first_scenarios.push_back(scenario);
      return;
    }
  kinds_.push_back(Kind{key, message, 1, {scenario}});
}

std::vector<std::string> WarningSummary::lines(size_t total) const {
  std::vector<std::string> out;
  for (const auto& k : kinds_) {
    std::string at;
    for (size_t i = 0; i < k.first_scenarios.size(); ++i) at += (i ? ", " : "") + std::to_string(k.first_scenarios[i]);
    if (k.count > k.first_scenarios.size()) at += ", ...";
    out.push_back(k.first_message + " (scenario " + std::to_string(k.first_scenarios[0]) + "; this warning in " + std::to_string(k.count) +
                  " of " + std::to_string(total) + " scenarios: " + at + "; --verbose lists each)");
  }
  return out;
}

namespace {
/// The comma-separated fields of text[b, e), spaces around each trimmed (and a trailing '\r').
std::vector<std::string> csvFields(const std::string& text, size_t b, size_t e) {
  std::vector<std::string> out;
  auto trim = [&](size_t x, size_t y) {
    while (x < y && (text[x] == ' ' || text[x] == '\t')) ++x;
    while (y > x && (text[y - 1] == ' ' || text[y - 1] == '\t' || text[y - 1] == '\r')) --y;
    out.push_back(text.substr(x, y - x));
  };
  for (size_t x = b;;) {
    size_t c = text.find(',', x);
    if (c == std::string::npos || c >= e) {
      trim(x, e);
      return out;
    }
    trim(x, c);
    x = c + 1;
  }
}

/// The end of the line starting at b (its '\n', or the end of the text).
size_t lineEnd(const std::string& text, size_t b) {
  size_t e = text.find('\n', b);
  return e == std::string::npos ? text.size() : e;
}

/// Checks one row's fields against the header: as many values as keys, none empty.
void checkRow(const std::string& where, const std::vector<std::string>& f, const std::vector<std::string>& keys) {
  if (f.size() > keys.size())
    throw InputError(
        where, "",
        std::to_string(f.size()) + " values, the header names " + std::to_string(keys.size()) + " keys (the last is " + keys.back() + ")");
  if (f.size() < keys.size())
    throw InputError(
        where, "", "no value for " + keys[f.size()] + " (" + std::to_string(f.size()) + " of " + std::to_string(keys.size()) + " values)");
  for (size_t k = 0; k < f.size(); ++k)
    if (f[k].empty()) throw InputError(where, "", "empty value for " + keys[k]);
}
}  // namespace

PointList::PointList(const std::string& path) : file_(path) {
  text_ = readTextFile(path, size_t{1} << 30, "points file");
  const size_t h_end = lineEnd(text_, 0);
  keys_ = csvFields(text_, 0, h_end);
  std::set<std::string> seen;
  for (const auto& k : keys_) {
    if (k.empty())
      throw InputError(path + ":1", "", "an empty key in the header (expected KEY,KEY,... naming the overrides, e.g. impact.human.mass)");
    if (k.find_first_of(" \"=") != std::string::npos)
      throw InputError(path + ":1", "", "'" + k + "' is not an override key (expected e.g. impact.human.mass)");
    if (!seen.insert(k).second) throw InputError(path + ":1", "", "the key " + k + " is named twice");
  }
  for (size_t b = h_end + 1; b < text_.size();) {
    const size_t e = lineEnd(text_, b);
    const std::string where = path + ":" + std::to_string(starts_.size() + 2);
    if (e == b || (e == b + 1 && text_[b] == '\r')) {
      if (e >= text_.size() - 1) break;  // the final newline
      throw InputError(where, "", "an empty line (every line after the header is one scenario)");
    }
    checkRow(where, csvFields(text_, b, e), keys_);
    starts_.push_back(b);
    b = e + 1;
  }
  if (starts_.empty()) throw InputError(path, "", "no scenarios: the header line is followed by no rows of values");
}

std::vector<Override> PointList::point(size_t i) const {
  const size_t b = starts_[i];
  std::vector<std::string> f = csvFields(text_, b, lineEnd(text_, b));
  std::vector<Override> p(keys_.size());
  for (size_t k = 0; k < keys_.size(); ++k) p[k] = {keys_[k], std::move(f[k])};
  return p;
}

void parallelFor(size_t n, int jobs, const std::function<void(size_t)>& fn) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  int nt = std::max(1, std::min<int>(jobs, static_cast<int>(n)));
  std::vector<std::thread> threads;
  for (int k = 1; k < nt; ++k) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace hstool
