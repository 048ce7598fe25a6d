// The sweep runner (io/sweep_runner.hpp) on a toy "analysis" whose rows are known by construction
// (row i is "i,<i*i>"), so the expected bytes are written here independently of the runner: the
// output does not depend on the thread count or the chunk size, shards concatenate to the whole, the
// CSV header comes once (also for an empty slice), JSON is one array, a failing point's error is the
// lowest index's for any thread count, and a failing verdict is reported.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hstool/io/sweep_runner.hpp"

using namespace hstool;

namespace {

std::string tmpPath(const std::string& name) { return ::testing::TempDir() + "hs-sweep-" + name; }

std::string readAll(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

SweepHandlers toy(bool json, size_t fail_at = static_cast<size_t>(-1)) {
  SweepHandlers h;
  h.validate = [](size_t) {};
  h.run = [json, fail_at](size_t i, bool with_header) {
    if (i >= fail_at) throw std::runtime_error("point " + std::to_string(i));
    SweepRow r;
    r.text = json ? "  {\"i\": " + std::to_string(i) + "}" : std::to_string(i) + "," + std::to_string(i * i) + "\n";
    if (with_header) r.csv_header = "i,i2\n";
    r.pass = i != 5;
    return r;
  };
  h.empty_header = [] { return std::string("i,i2\n"); };
  return h;
}

std::string run(SweepRunOptions o, const SweepHandlers& h, const std::string& name, bool* fail = nullptr) {
  const std::string p = tmpPath(name);
  TextSink out(p);
  const bool f = runSweep(o, h, out);
  out.close();
  if (fail) *fail = f;
  return readAll(p);
}

std::string expectedCsv(size_t first, size_t last, bool header) {
  std::string s = header ? "i,i2\n" : "";
  for (size_t i = first; i < last; ++i) s += std::to_string(i) + "," + std::to_string(i * i) + "\n";
  return s;
}

}  // namespace

TEST(SweepRunner, SameBytesForAnyThreadCountAndChunkSize) {
  SweepRunOptions o;
  o.grid_n = 10;
  o.slice = {0, 10};
  o.csv = o.swept = true;
  bool fail = false;
  for (int jobs : {1, 2, 4})
    for (size_t chunk : {1u, 3u, 128u}) {
      o.jobs = jobs;
      o.chunk = chunk;
      EXPECT_EQ(run(o, toy(false), "a.csv", &fail), expectedCsv(0, 10, true)) << jobs << " " << chunk;
      EXPECT_TRUE(fail);  // point 5 does not pass
    }
}

TEST(SweepRunner, ShardsConcatenateToTheWholeAndAnEmptySliceKeepsItsHeader) {
  // shardSlice: the K-th of N contiguous slices, floor(n (K-1) / N) to floor(n K / N): for n = 10,
  // N = 3: [0, 3), [3, 6), [6, 10); for n = 2, N = 5 slice 1 is empty
  EXPECT_EQ(shardSlice(10, Shard{1, 3}).last, 3u);
  EXPECT_EQ(shardSlice(10, Shard{2, 3}).first, 3u);
  EXPECT_EQ(shardSlice(10, Shard{3, 3}).last, 10u);
  SweepRunOptions o;
  o.grid_n = 10;
  o.csv = o.swept = true;
  o.chunk = 4;
  std::string all;
  for (int k = 1; k <= 3; ++k) {
    o.slice = shardSlice(10, Shard{k, 3});
    o.header = k == 1;
    all += run(o, toy(false), "s" + std::to_string(k) + ".csv");
  }
  EXPECT_EQ(all, expectedCsv(0, 10, true));
  o.grid_n = 2;
  o.slice = shardSlice(2, Shard{1, 5});
  o.header = true;
  EXPECT_EQ(o.slice.first, o.slice.last);
  EXPECT_EQ(run(o, toy(false), "empty.csv"), "i,i2\n");
}

TEST(SweepRunner, JsonIsOneArrayAndAnUnsweptRunOneDocument) {
  SweepRunOptions o;
  o.grid_n = 3;
  o.slice = {0, 3};
  o.swept = true;
  o.chunk = 2;
  EXPECT_EQ(run(o, toy(true), "a.json"), "[\n  {\"i\": 0},\n  {\"i\": 1},\n  {\"i\": 2}\n]\n");
  o.grid_n = 1;
  o.slice = {0, 1};
  o.swept = false;
  bool done = false;
  SweepHandlers h = toy(true);
  h.single_done = [&] { done = true; };
  EXPECT_EQ(run(o, h, "one.json"), "  {\"i\": 0}");
  EXPECT_TRUE(done);
}

TEST(SweepRunner, TheLowestFailingPointsErrorWhateverTheThreads) {
  SweepRunOptions o;
  o.grid_n = 20;
  o.slice = {0, 20};
  o.csv = o.swept = true;
  o.chunk = 8;
  for (int jobs : {1, 3}) {
    o.jobs = jobs;
    const std::string p = tmpPath("fail.csv");
    std::remove(p.c_str());
    try {
      TextSink out(p);
      runSweep(o, toy(false, 11), out);
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "point 11");
    }
    EXPECT_FALSE(std::ifstream(p).good());  // the file is written only when the run completes
  }
}
