// Parameter sweeps over scenario scalars, run in parallel with a deterministic order.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "hstool/model/config.hpp"

namespace hstool {

/// One swept key: `key=from:to:step` (inclusive, step > 0) or `key=a,b,c`. A range of decimal
/// numbers is stepped in exact decimal arithmetic and every value keeps all its digits (the text a
/// row is labelled with is the value it is computed with).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;  ///< as override texts, in order
};

/// Parses one --sweep argument; InputError("--sweep", ...) when malformed or empty.
SweepAxis parseSweep(const std::string& text, const std::string& flag = "--sweep");  ///< flag: named in errors

/// Refuses a key swept twice, and a key both --set and swept (the rows would be labelled with one
/// value and computed with another). InputError("--sweep KEY" or "--set KEY", ...).
void checkSweepKeys(const std::vector<SweepAxis>& axes, const std::vector<Override>& sets);

/// The grid of all combinations, first axis slowest (row-major), as override lists.
std::vector<std::vector<Override>> sweepGrid(const std::vector<SweepAxis>& axes);

/// The number of grid points (the product of the axes' sizes; 1 without axes), and point i of the
/// grid in sweepGrid's order, made on demand (a streamed sweep never holds the whole grid).
size_t gridSize(const std::vector<SweepAxis>& axes);
std::vector<Override> gridPoint(const std::vector<SweepAxis>& axes, size_t i);

/// A slice of a sweep: --shard K/N (1 <= K <= N).
struct Shard {
  int k = 1, n = 1;
};
Shard parseShard(const std::string& text);  ///< InputError("--shard", ...) when malformed

/// The warnings of a sweep, each kind once: messages that differ only in their numbers are one kind,
/// reported with its count, the first scenarios it applies to, and the first full message (a
/// 100,000-point sweep prints a few lines, not one per scenario). Scenarios are numbered from 1.
class WarningSummary {
 public:
  void add(size_t scenario, const std::string& message);
  /// One line per kind, in order of first appearance ("... (in 3 of 10 scenarios: 1, 4, 7)").
  std::vector<std::string> lines(size_t total_scenarios) const;
  bool empty() const { return kinds_.empty(); }

 private:
  struct Kind {
    std::string key, first_message;
    size_t count = 0;
    std::vector<size_t> first_scenarios;
  };
  std::vector<Kind> kinds_;
};

/// Runs fn(i) for i in [0, n) on `jobs` threads. Every index runs; the exception of the lowest
/// failing index is rethrown after all threads have finished, so failures are deterministic too.
void parallelFor(size_t n, int jobs, const std::function<void(size_t)>& fn);

}  // namespace hstool
