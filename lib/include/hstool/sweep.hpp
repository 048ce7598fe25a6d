// Parameter sweeps over scenario scalars, run in parallel with a deterministic order.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "hstool/config.hpp"

namespace hstool {

/// One swept key: `key=from:to:step` (inclusive, step > 0) or `key=a,b,c`.
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;  ///< as override texts, in order
};

/// Parses one --sweep argument; InputError("--sweep", ...) when malformed or empty.
SweepAxis parseSweep(const std::string& text);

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

/// Runs fn(i) for i in [0, n) on `jobs` threads. Every index runs; the exception of the lowest
/// failing index is rethrown after all threads have finished, so failures are deterministic too.
void parallelFor(size_t n, int jobs, const std::function<void(size_t)>& fn);

}  // namespace hstool
