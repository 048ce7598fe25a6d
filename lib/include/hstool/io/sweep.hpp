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

/// A list of scenarios (--points FILE.csv) instead of a grid: the header line names the override keys,
/// every further line is one scenario's values (override texts, as after --set KEY=), in file order.
/// The file is read and checked once (a row with too few or too many values, or an empty one, is an
/// InputError naming FILE:LINE and the column's key); a point's overrides are made on demand from the
/// text, so only the file and one offset per row are held.
class PointList {
 public:
  PointList() = default;
  explicit PointList(const std::string& path);
  const std::string& file() const { return file_; }
  const std::vector<std::string>& keys() const { return keys_; }
  size_t size() const { return starts_.size(); }
  size_t line(size_t i) const { return i + 2; }  ///< row i's line in the file (the header is line 1)
  std::vector<Override> point(size_t i) const;

 private:
  std::string file_, text_;
  std::vector<std::string> keys_;
  std::vector<size_t> starts_;  ///< offset of each row's first character in text_
};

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
