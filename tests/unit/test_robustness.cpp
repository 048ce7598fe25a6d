// Issue 15 regression tests: hostile input, lost or silently wrong output. Each test names the item
// of the issue it covers; the expected behaviour is the documented contract (docs/formats.md,
// "Limits"), not a value read back from the program.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"
#include "hstool/io/sweep.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {
std::string tempPath(const std::string& name) { return ::testing::TempDir() + "hstool-robust-" + name; }
void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}
std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
const char* kRobot = R"({"format": "hs-tool/robot/1", "name": "one", "notes": NOTES,
  "links": [{"name": "l1", "mass": 1, "shape": {"type": "rod", "length": 1}}],
  "joints": [{"name": "j1", "type": "revolute", "parent": "base", "child": "l1", "axis": [0, 0, 1],
              "limits": {"lower_deg": 10, "upper_deg": 20}}]})";
std::string robotWithNotes(const std::string& notes) {
  std::string s = kRobot;
  s.replace(s.find("NOTES"), 5, notes);
  return s;
}
}  // namespace

// Item 4: a document nested 10,000 deep (20 KB) is refused before any recursion, naming the pointer.
TEST(Robustness, DeepNestingIsRefusedWithItsPointer) {
  const std::string deep = std::string(10000, '[') + std::string(10000, ']');
  const std::string path = tempPath("deep.json");
  writeFile(path, robotWithNotes(deep));
  const std::string e = errorOf([&] { loadConfig(path); });
  EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e;
  EXPECT_NE(e.find(path + ": /notes/0/0/0"), std::string::npos) << e;
  // 63 levels below the top-level object are fine (64 in all)
  writeFile(path, robotWithNotes(std::string(63, '[') + std::string(63, ']')));
  EXPECT_EQ(errorOf([&] { loadConfig(path, {{"joints.0.limits.lower_deg", "-10"}}); }), "");
  // the same for a --set value
  EXPECT_NE(errorOf([&] { loadConfig(path, {{"name", deep}}); }).find("nested deeper"), std::string::npos);
}

// Item 7: duplicate keys are refused with the pointer of the second one (the last would win).
TEST(Robustness, DuplicateKeysAreRefused) {
  const std::string e = errorOf([] { parseJsonChecked(R"({"impact": {"force_limit": "seed000-pain", "force_limit": 1e6}})", "s.json"); });
  EXPECT_NE(e.find("s.json: /impact/force_limit: duplicate key 'force_limit'"), std::string::npos) << e;
  // keys repeated in different objects are fine; arrays of objects too
  EXPECT_EQ(errorOf([] { parseJsonChecked(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", "s.json"); }), "");
  const std::string e2 = errorOf([] { parseJsonChecked(R"({"c": [{"x": 1}, {"x": 2, "x": 3}]})", "s.json"); });
  EXPECT_NE(e2.find("/c/1/x: duplicate key"), std::string::npos) << e2;
}

// Items 5, 6, 13: outputs go to a temporary file renamed on success; a failed run leaves FILE as it
// was; a full device is an OutputError (exit 1), never silence.
TEST(Robustness, OutputsAreAllOrNothing) {
  const std::string path = tempPath("out.csv");
  writeFile(path, "old contents\n");
  {
    TextSink sink(path);
    sink.write("header\nrow 1\n");
    EXPECT_EQ(readFile(path), "old contents\n");  // nothing replaced before close()
    // no close(): as when a sweep fails midway
  }
  EXPECT_EQ(readFile(path), "old contents\n");
  writeText("new\n", path);
  EXPECT_EQ(readFile(path), "new\n");
  // no temporary file is left beside it
  const std::string dir = ::testing::TempDir();
  std::string listing;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().find(".hstool-robust-out.csv.hs-tool-") != std::string::npos) listing += e.path().string();
  EXPECT_EQ(listing, "");
  // a full device fails (written directly: it is not a regular file)
  if (exists("/dev/full")) {
    const std::string e = errorOf([] { writeText(std::string(100000, 'x'), "/dev/full"); });
    EXPECT_NE(e.find("/dev/full: write failed"), std::string::npos) << e;
    EXPECT_THROW(writeText("x", "/dev/full"), OutputError);
  }
  // a directory is not an output
  EXPECT_THROW(writeText("x", dir), OutputError);
}

// Item 8: a key swept twice (or both --set and swept) is refused.
TEST(Robustness, KeySweptTwiceIsRefused) {
  std::vector<SweepAxis> axes = {parseSweep("impact.human.speed=0.1,0.2"), parseSweep("impact.human.speed=0.3,0.4")};
  EXPECT_NE(errorOf([&] { checkSweepKeys(axes, {}); }).find("swept twice"), std::string::npos);
  axes.pop_back();
  EXPECT_EQ(errorOf([&] { checkSweepKeys(axes, {}); }), "");
  EXPECT_NE(errorOf([&] { checkSweepKeys(axes, {{"impact.human.speed", "1"}}); }).find("also swept"), std::string::npos);
}

// Item 9: sweep values keep every digit (exact decimal stepping); the label is the computed value.
TEST(Robustness, SweepValuesKeepFullPrecision) {
  SweepAxis a = parseSweep("impact.human.mass=1000000000000000:1000000000000005:1");
  ASSERT_EQ(a.values.size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(a.values[i], "100000000000000" + std::to_string(i));
  SweepAxis b = parseSweep("x=0.1:1.0:0.1");  // decimal arithmetic: 0.3, not 0.30000000000000004, and 1.0 included
  ASSERT_EQ(b.values.size(), 10u);
  EXPECT_EQ(b.values[2], "0.3");
  EXPECT_EQ(b.values[9], "1");
  SweepAxis c = parseSweep("x=-2.5e-3:2.5e-3:1.25e-3");
  std::vector<std::string> want = {"-0.0025", "-0.00125", "0", "0.00125", "0.0025"};
  EXPECT_EQ(c.values, want);
  SweepAxis d = parseSweep("x=0.123456789012345:0.123456789012346:0.000000000000001");
  ASSERT_EQ(d.values.size(), 2u);
  EXPECT_EQ(d.values[1], "0.123456789012346");
  // hex is not a decimal number
  EXPECT_THROW(parseSweep("x=0x10:0x20:1"), InputError);
  // the JSON echo of a sweep value is exact too (the summary's numbers keep 10 digits)
  OJson j;
  j["sweep"] = OJson{{"impact.human.mass", 1000000000000005.0}};
  j["peak_force_N"] = 1000000000000005.0;
  EXPECT_EQ(toJsonText(j), "{\n  \"sweep\": {\n    \"impact.human.mass\": 1000000000000005\n  },\n  \"peak_force_N\": 1e+15\n}\n");
}

// Item 12: round-off clean-up is relative to the array it appears in; a scalar keeps its value.
TEST(Robustness, ResidueIsRelativeToTheQuantity) {
  EXPECT_EQ(formatNumber(5e-16), "5e-16");  // a true 5e-16 J stays
  OJson j;
  j["energy_J"] = 5e-16;
  j["tau_Nm"] = OJson::array({10.0, 1e-33, -3.0});   // 1e-33 beside 10: residue
  j["tiny_inertia"] = OJson::array({2e-15, 1e-15});  // all small: real values
  j["M"] = OJson::array({OJson::array({4.0, 1e-17}), OJson::array({1e-17, 2.0})});
  EXPECT_EQ(toJsonText(j),
            "{\n  \"energy_J\": 5e-16,\n  \"tau_Nm\": [10, 0, -3],\n  \"tiny_inertia\": [2e-15, 1e-15],\n"
            "  \"M\": [\n    [4, 0],\n    [0, 2]\n  ]\n}\n");
}

// Item 10: a robot file used as a config is checked against its joint limits (q = 0 here).
TEST(Robustness, RobotFileConfigIsCheckedAgainstLimits) {
  const std::string path = tempPath("limits.json");
  writeFile(path, robotWithNotes("\"x\""));
  Scenario sc = loadConfig(path);  // loading alone does not (info shows any q)
  const std::string e = errorOf([&] { checkStateWithinLimits(sc); });
  EXPECT_NE(e.find(path + ": /joints/0/limits: joint 'j1' at 0 is outside its limits"), std::string::npos) << e;
  sc.state.q[0] = 15 * M_PI / 180;
  EXPECT_EQ(errorOf([&] { checkStateWithinLimits(sc); }), "");
}

// Item 18: a _deg value whose radians overflow is refused, not taken as an infinite limit.
TEST(Robustness, HugeDegreesAreRefused) {
  const std::string path = tempPath("deg.json");
  writeFile(path, robotWithNotes("\"x\""));
  const std::string e = errorOf([&] { loadConfig(path, {{"joints.0.limits.upper_deg", "1e308"}}); });
  EXPECT_NE(e.find("/joints/0/limits/upper_deg: out of range"), std::string::npos) << e;
}

// Items 15, 17: JSON and CSV inputs are bounded and their cells are strict decimal numbers.
TEST(Robustness, InputsAreBoundedAndStrict) {
  if (exists("/dev/zero")) {
    const std::string e = errorOf([] { readJsonFile("/dev/zero"); });
    EXPECT_NE(e.find("/dev/zero: larger than 16 MiB"), std::string::npos) << e;
    const std::string c = errorOf([] { CsvReader r("/dev/zero", "t_s"); });
    EXPECT_NE(c.find("/dev/zero: line 1: longer than 1 MiB"), std::string::npos) << c;
  }
  EXPECT_NE(errorOf([] { readJsonFile(::testing::TempDir()); }).find("is a directory"), std::string::npos);
  EXPECT_NE(errorOf([] { CsvReader r(::testing::TempDir(), "t_s"); }).find("is a directory"), std::string::npos);
  // strict numbers
  EXPECT_EQ(parseNumberText("0x10"), std::nullopt);
  EXPECT_EQ(parseNumberText("inf"), std::nullopt);
  EXPECT_EQ(parseNumberText("nan"), std::nullopt);
  EXPECT_EQ(parseNumberText("1e999"), std::nullopt);
  EXPECT_EQ(parseNumberText("abc"), std::nullopt);
  EXPECT_EQ(parseNumberText("1.5x"), std::nullopt);
  EXPECT_EQ(parseNumberText(" -2.5e-3\r"), -2.5e-3);
  EXPECT_EQ(parseNumberText("+.5"), 0.5);
  // a UTF-8 byte-order mark is dropped from the header; a row cap is an error with its line
  const std::string path = tempPath("bom.csv");
  writeFile(path, "\xEF\xBB\xBFt_s,q_j1\n0,1\n0.1,2\n0.2,3\n");
  CsvReader r(path, "t_s,q_j1", /*max_rows=*/2);
  EXPECT_EQ(r.header()[0], "t_s");
  std::vector<std::string> cells;
  ASSERT_TRUE(r.next(cells));
  EXPECT_EQ(r.number(cells, 1), 1.0);
  ASSERT_TRUE(r.next(cells));
  EXPECT_NE(errorOf([&] { r.next(cells); }).find("line 4: more than 2 data rows"), std::string::npos);
  writeFile(path, "t_s,q_j1\nabc,1\n");
  CsvReader r2(path, "t_s,q_j1");
  ASSERT_TRUE(r2.next(cells));
  EXPECT_NE(errorOf([&] { r2.number(cells, 0); }).find("line 2: column t_s: 'abc' is not a finite decimal number"), std::string::npos);
}

// Item 19: a sweep's warnings are reported once per kind with a count.
TEST(Robustness, SweepWarningsAreSummarized) {
  WarningSummary w;
  for (size_t i = 1; i <= 100000; ++i)
    w.add(i, "the cover bottomed out (compression " + fmtNum(0.06 + 1e-7 * static_cast<double>(i)) + " m >= thickness 0.06 m)");
  w.add(7, "joint 'j3' turned 25 deg while in contact");
  const auto lines = w.lines(100000);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("in 100000 of 100000 scenarios: 1, 2, 3, 4, 5, ..."), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("joint 'j3' turned 25 deg"), std::string::npos);
  EXPECT_NE(lines[1].find("in 1 of 100000 scenarios: 7;"), std::string::npos) << lines[1];
}
