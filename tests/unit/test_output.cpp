#include <gtest/gtest.h>

#include <cmath>

#include "hstool/core/error.hpp"
#include "hstool/io/output.hpp"

using namespace hstool;

TEST(Output, NumbersHaveTenSignificantDigits) {
  EXPECT_EQ(formatNumber(M_PI), "3.141592654");
  EXPECT_EQ(formatNumber(-0.0), "0");
  EXPECT_EQ(formatNumber(1e-33), "1e-33");  // a scalar keeps its value (residue is cleaned only in arrays: test_robustness)
  EXPECT_EQ(formatNumber(2.5e-9), "2.5e-09");
  EXPECT_THROW(formatNumber(std::nan(""), "peak_force_N"), AnalysisError);
}

TEST(Output, JsonKeepsInsertionOrderAndRefusesNaN) {
  OJson j;
  j["zeta"] = 1.0;
  j["alpha"] = OJson::array({1.0, 2.5});
  j["name"] = "x";
  EXPECT_EQ(toJsonText(j), "{\n  \"zeta\": 1,\n  \"alpha\": [1, 2.5],\n  \"name\": \"x\"\n}\n");
  j["bad"] = std::numeric_limits<double>::infinity();
  try {
    toJsonText(j);
    FAIL();
  } catch (const AnalysisError& e) {
    EXPECT_NE(std::string(e.what()).find("/bad"), std::string::npos);
  }
}

TEST(Output, CsvQuotesWhenNeeded) {
  Table t;
  t.header = {"case", "peak_force_N"};
  t.rows.push_back({std::string("a,b"), 50.0});
  t.rows.push_back({std::string("plain"), 1.25});
  EXPECT_EQ(toCsvText(t), "case,peak_force_N\n\"a,b\",50\nplain,1.25\n");
  EXPECT_EQ(toCsvText(t, false), "\"a,b\",50\nplain,1.25\n");
}
