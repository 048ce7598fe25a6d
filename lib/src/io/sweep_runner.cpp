#include "hstool/io/sweep_runner.hpp"

#include <algorithm>
#include <iostream>

namespace hstool {

SweepSlice shardSlice(size_t grid_n, const Shard& sh) {
  return {grid_n * static_cast<size_t>(sh.k - 1) / static_cast<size_t>(sh.n),
          grid_n * static_cast<size_t>(sh.k) / static_cast<size_t>(sh.n)};
}

namespace {

/// Every point of the slice validated first, in order, a block at a time on the threads (parallelFor
/// rethrows the lowest failing index's error), so an input error comes before any simulation.
void validateSlice(const SweepRunOptions& o, const SweepHandlers& h) {
  const size_t first = o.slice.first, last = o.slice.last;
  if (last - first <= 1) return;
  for (size_t b0 = first; b0 < last; b0 += 4096) parallelFor(std::min(last, b0 + 4096) - b0, o.jobs, [&](size_t i) { h.validate(b0 + i); });
}

void progressBar(size_t done, size_t total) {
  const int width = 40, fill = static_cast<int>(width * done / total);
  std::cerr << "\r[" << std::string(static_cast<size_t>(fill), '#') << std::string(static_cast<size_t>(width - fill), ' ') << "] " << done
            << "/" << total << " scenarios" << std::flush;
}

/// One chunk's rows in grid order: the header before the first chunk, then the rows (JSON elements
/// separated by commas; a single unswept JSON document as it is).
void writeChunk(const SweepRunOptions& o, const std::vector<SweepRow>& rows, size_t c0, bool& header_done, TextSink& out) {
  if (o.csv && !header_done && o.header) out.write(rows[0].csv_header);
  header_done = true;
  if (!o.csv && !o.swept) {
    out.write(rows[0].text);
    return;
  }
  std::string block;
  for (size_t i = 0; i < rows.size(); ++i) {
    block += rows[i].text;
    if (!o.csv) block += c0 + i + 1 < o.slice.last ? ",\n" : "\n";
  }
  out.write(block);
}

}  // namespace

bool runSweep(const SweepRunOptions& o, const SweepHandlers& h, TextSink& out) {
  validateSlice(o, h);
  const size_t first = o.slice.first, last = o.slice.last;
  bool any_fail = false, header_done = false;
  WarningSummary warnings;
  if (!o.csv && o.swept) out.write("[\n");
  std::vector<SweepRow> rows;
  for (size_t c0 = first; c0 < last; c0 += o.chunk) {
    const size_t c1 = std::min(last, c0 + o.chunk);
    rows.assign(c1 - c0, SweepRow{});
    parallelFor(c1 - c0, o.jobs, [&](size_t i) { rows[i] = h.run(c0 + i, c0 + i == first); });
    for (size_t i = 0; i < rows.size(); ++i) {
      any_fail = any_fail || !rows[i].pass;
      for (const auto& w : rows[i].warnings) {
        if (o.grid_n > 1 && !o.verbose)
          warnings.add(c0 + i + 1, w);
        else
          std::cerr << "hs-tool: warning: " << (o.grid_n > 1 ? "scenario " + std::to_string(c0 + i + 1) + ": " : std::string()) << w
                    << "\n";
      }
    }
    writeChunk(o, rows, c0, header_done, out);
    if (o.progress) progressBar(c1 - first, last - first);
    if (last - first == 1 && h.single_done) h.single_done();
  }
  if (o.csv && !header_done && o.header) out.write(h.empty_header());
  if (o.progress) std::cerr << "\n";
  for (const auto& w : warnings.lines(last - first)) std::cerr << "hs-tool: warning: " << w << "\n";
  if (!o.csv && o.swept) out.write("]\n");
  return any_fail;
}

}  // namespace hstool
