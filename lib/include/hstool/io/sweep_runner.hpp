// The sweep runner: a slice of a grid of scenarios run on threads in fixed-size chunks, each chunk's
// rows written in grid order as soon as it is done (memory does not grow with the grid), with the
// CSV header once, JSON as one array, a progress bar and the warnings summarized. It knows nothing of
// the analysis: the caller's handlers validate, run and format one grid point. The output is the same
// bytes for any thread count, and the slices of a sharded grid concatenate to the unsharded output.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "hstool/io/output.hpp"
#include "hstool/io/sweep.hpp"

namespace hstool {

/// The K-th of N contiguous slices [first, last) of a grid of n points (--shard K/N).
struct SweepSlice {
  size_t first = 0, last = 0;
};
SweepSlice shardSlice(size_t grid_n, const Shard& shard);

struct SweepRunOptions {
  size_t grid_n = 1;       ///< points in the whole grid (messages number them from 1)
  SweepSlice slice{0, 1};  ///< the points to run
  int jobs = 1;
  bool csv = false;       ///< CSV rows; otherwise JSON: an array when swept, one document when not
  bool swept = false;     ///< there are sweep axes
  bool header = true;     ///< the CSV header row (false: --no-header, for later slices)
  bool progress = false;  ///< a progress bar on stderr
  bool verbose = false;   ///< every scenario's warnings, instead of each kind once
  size_t chunk = 128;     ///< points per chunk: fixed, so a failing sweep writes the same rows for any jobs
};

/// One grid point's output, made on a worker thread.
struct SweepRow {
  std::string text;        ///< a CSV row, a JSON array element (without its separator), or the whole JSON document (not swept)
  std::string csv_header;  ///< the CSV header line, when asked for
  std::vector<std::string> warnings;
  bool pass = true;
};

struct SweepHandlers {
  /// Checks grid point i's input (throws InputError naming the point); run before any simulation.
  std::function<void(size_t i)> validate;
  /// Runs and formats grid point i; `with_header`: also the CSV header line.
  std::function<SweepRow(size_t i, bool with_header)> run;
  /// The CSV header of an empty slice (it still carries one).
  std::function<std::string()> empty_header;
  /// After a one-point slice's output is written (its time series and plot).
  std::function<void()> single_done;
};

/// Runs the slice, writing into `out` (not closed). True when any point's `pass` was false.
bool runSweep(const SweepRunOptions& o, const SweepHandlers& h, TextSink& out);

}  // namespace hstool
