#include "hstool/sweep.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include "hstool/error.hpp"

namespace hstool {

namespace {
bool toNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}
}  // namespace

SweepAxis parseSweep(const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError("--sweep", "", "expected KEY=FROM:TO:STEP or KEY=A,B,C, got '" + text + "'");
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
      throw InputError("--sweep " + a.key, "", "expected FROM:TO:STEP with three numbers, got '" + spec + "'");
    if (!(step > 0)) throw InputError("--sweep " + a.key, "", "STEP must be > 0 (got " + fmtNum(step) + ")");
    if (to < from) throw InputError("--sweep " + a.key, "", "empty sweep range: TO (" + fmtNum(to) + ") < FROM (" + fmtNum(from) + ")");
    double count = std::floor((to - from) / step + 1e-9) + 1;
    if (count > 1e7) throw InputError("--sweep " + a.key, "", "more than 10^7 values");
    for (long i = 0; i < static_cast<long>(count); ++i) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.12g", from + static_cast<double>(i) * step);  // 0.1*3 -> 0.3, not 0.30000000000000004
      a.values.push_back(buf);
    }
  } else {
    std::stringstream ss(spec);
    std::string p;
    while (std::getline(ss, p, ',')) {
      if (p.empty()) throw InputError("--sweep " + a.key, "", "empty value in list '" + spec + "'");
      a.values.push_back(p);
    }
  }
  if (a.values.empty()) throw InputError("--sweep " + a.key, "", "empty sweep");
  return a;
}

std::vector<std::vector<Override>> sweepGrid(const std::vector<SweepAxis>& axes) {
  double total = 1;
  for (const auto& a : axes) total *= static_cast<double>(a.values.size());
  if (total > 1e7) throw InputError("--sweep", "", "the grid has " + fmtNum(total) + " scenarios; at most 10^7 in one run (use several runs)");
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

size_t gridSize(const std::vector<SweepAxis>& axes) {
  double total = 1;
  for (const auto& a : axes) total *= static_cast<double>(a.values.size());
  if (total > 1e9) throw InputError("--sweep", "", "the grid has " + fmtNum(total) + " scenarios; at most 10^9 in one grid (split it over several runs)");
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
