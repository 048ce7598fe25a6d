// The path-tracking JSON reader (model/json_reader.hpp) on its own (issue 16: a piece that now stands
// alone): every error names the file and the JSON pointer of the offending value and says what was
// expected; unknown keys are refused with the nearest known one; defaults apply only when absent.
// The expected texts are the reader's contract as docs/formats.md states it.
#include <gtest/gtest.h>

#include <functional>

#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"

using namespace hstool;

namespace {
InputError errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}
}  // namespace

TEST(JsonReader, NumbersChecksAndDefaults) {
  const Json j = Json::parse(R"({"a": 2.5, "neg": -1, "s": "x", "list": [1, 2, 3]})");
  JsonView v(j, "f.json", "/blk");
  EXPECT_EQ(v.number("a", Check::Positive), 2.5);
  EXPECT_EQ(v.number("missing", 7.0), 7.0);  // the default only when absent
  const InputError neg = errorOf([&] { v.number("neg", Check::Positive); });
  EXPECT_EQ(neg.file(), "f.json");
  EXPECT_EQ(neg.pointer(), "/blk/neg");
  const InputError str = errorOf([&] { v.number("s"); });
  EXPECT_EQ(str.pointer(), "/blk/s");
  EXPECT_EQ(*v.numbers("list", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(errorOf([&] { v.numbers("list", 2); }).pointer(), "/blk/list");
  EXPECT_EQ(errorOf([&] { v.number("missing"); }).pointer(), "/blk/missing");  // required without a default
}

TEST(JsonReader, ChoicesAndUnknownKeysSayWhatWasExpected) {
  const Json j = Json::parse(R"({"mode": "hybird", "strategy": "rigid"})");
  JsonView v(j, "f.json", "/impact");
  const InputError c = errorOf([&] { v.choice("mode", {"hybrid", "held", "passive"}); });
  EXPECT_EQ(c.pointer(), "/impact/mode");
  EXPECT_NE(c.message().find("expected one of: hybrid held passive"), std::string::npos) << c.message();
  EXPECT_NE(c.message().find("did you mean 'hybrid'?"), std::string::npos) << c.message();
  JsonView w(j, "f.json", "/impact");
  w.string("strategy");
  const InputError u = errorOf([&] { w.finish(); });  // "mode" was never read: an unknown key
  EXPECT_EQ(u.pointer(), "/impact/mode");
  EXPECT_EQ(closest("stratgy", {"strategy", "contact"}), "strategy");
  EXPECT_EQ(closest("zzzzzz", {"strategy", "contact"}), "");
}

TEST(JsonReader, CheckedParseRefusesDuplicateKeysAndDeepNesting) {
  EXPECT_EQ(errorOf([] { parseJsonChecked(R"({"a": 1, "a": 2})", "d.json"); }).file(), "d.json");
  std::string deep(100, '[');
  deep += std::string(100, ']');
  EXPECT_EQ(errorOf([&] { parseJsonChecked(deep, "n.json"); }).file(), "n.json");  // deeper than the documented 64
  std::string ok(60, '[');
  ok += std::string(60, ']');
  EXPECT_NO_THROW(parseJsonChecked(ok, "n.json"));
}
