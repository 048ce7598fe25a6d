// The assess HTML report (issue 19): self-contained, deterministic, escaped, and its plots keep every
// peak (the browser test, tests/report/, renders the shipped case in Chromium).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "hstool/analyses/assess_report.hpp"
#include "hstool/analyses/iso15066.hpp"

using namespace hstool;

namespace {

/// A hand-made result: 10,000 samples over 10 s, one region, ratio 0.5 everywhere but a single-sample
/// spike of 1.7 at sample 6,789, and one point.
AssessResult spikeResult() {
  AssessResult r;
  r.robot = "arm <&> \"test\"";
  r.scenario = "s";
  r.velocity_source = "qdot columns";
  r.spacing_m = 0.05;
  r.regions = {findBodyRegion("hand-fingers")};
  ContactPoint p;
  p.name = "link1/rod0";
  p.link = "link1";
  r.points = {p};
  r.samples = 10000;
  for (int i = 0; i < 10000; ++i) {
    AssessSampleWorst s;
    s.sample = i;
    s.t_s = i * 1e-3;
    s.region_max_ratio = {i == 6789 ? 1.7 : 0.5};
    s.worst.sample = i;
    s.worst.t_s = s.t_s;
    s.worst.point = 0;
    s.worst.region = 0;
    s.worst.ratio = s.region_max_ratio[0];
    r.per_sample.push_back(s);
  }
  r.max_ratio = 1.7;
  r.speed_scale_factor = 1 / 1.7;
  r.first_violation_t_s = 6.789;
  r.violation_samples = 1;
  r.worst = r.per_sample[6789].worst;
  AssessLinkRegionWorst lw;
  lw.link = "link1";
  lw.region = 0;
  lw.worst = r.worst;
  r.per_link_region = {lw};
  AssessInterval v;
  v.sample_start = v.sample_end = 6789;
  v.t_start_s = v.t_end_s = 6.789;
  v.worst = r.worst;
  r.violations = {v};
  return r;
}

}  // namespace

TEST(AssessReport, SelfContainedDeterministicEscaped) {
  const AssessResult r = spikeResult();
  const std::string a = assessHtmlReport(r, {}), b = assessHtmlReport(r, {});
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.find("<script"), std::string::npos);
  EXPECT_EQ(a.find("src="), std::string::npos);
  EXPECT_EQ(a.find("href="), std::string::npos);
  EXPECT_NE(a.find("arm &lt;&amp;&gt; &quot;test&quot;"), std::string::npos);  // escaped
  EXPECT_EQ(a.find("arm <&>"), std::string::npos);
  EXPECT_EQ(a.find("nan"), std::string::npos);
  EXPECT_NE(a.find("EXCEEDS"), std::string::npos);
  EXPECT_NE(a.find("factor <b>0.5882</b>"), std::string::npos);  // 1 / 1.7 = 0.588235 rounded down (4 significant digits)
  EXPECT_NE(a.find("speed / v_max = <b>1.7</b>"), std::string::npos);
  AssessReportContext c;
  c.warnings = {"mesh <collision> not used"};
  EXPECT_NE(assessHtmlReport(r, c).find("robot: mesh &lt;collision&gt; not used"), std::string::npos);
}

TEST(AssessReport, RoundsTowardTheSafeSide) {
  // a ratio of 1.19105 reads 1.192 (up), its factor 0.839595 reads 0.8395 (down); a ratio within 1e-3
  // of 1 gets 8 digits, so 1.00004 does not read as "1" (hand-rounded values)
  AssessResult r = spikeResult();
  r.max_ratio = 1.19105;
  r.speed_scale_factor = 1 / 1.19105;  // 0.83959531...
  std::string a = assessHtmlReport(r, {});
  EXPECT_NE(a.find("speed / v_max = <b>1.192</b>"), std::string::npos);
  EXPECT_NE(a.find("factor <b>0.8395</b>"), std::string::npos);
  r.max_ratio = 1.00004;
  r.speed_scale_factor = 1 / 1.00004;  // 0.99996000159...
  a = assessHtmlReport(r, {});
  EXPECT_NE(a.find("speed / v_max = <b>1.00004</b>"), std::string::npos);
  EXPECT_NE(a.find("factor <b>0.99996</b>"), std::string::npos);
}

TEST(AssessReport, PlotKeepsASingleSamplePeak) {
  // 10,000 samples in ~930 pixel columns: the one-sample spike of 1.7 must still be drawn. The plot's
  // y axis runs to 1.05 x 1.7 = 1.785 over ph = 126 px from y = 10: ratio 1.7 is at
  // 10 + 126 (1 - 1.7 / 1.785) = 16.00 (hand calculation from the layout constants in report.cpp).
  const std::string a = assessHtmlReport(spikeResult(), {});
  // (parsed by hand: std::regex recurses per character and overflows the stack on this long attribute
  // under AddressSanitizer)
  const size_t at = a.find("<polyline");
  ASSERT_NE(at, std::string::npos);
  const size_t from = a.find("points=\"", at) + 8, to = a.find('"', from);
  std::istringstream pts(a.substr(from, to - from));
  double ymin = 1e9, x = 0, y = 0;
  char comma = 0;
  int n = 0;
  while (pts >> x >> comma >> y) {
    ASSERT_EQ(comma, ',');
    ymin = std::min(ymin, y);
    ++n;
  }
  EXPECT_GT(n, 900);  // one or two vertices per pixel column
  EXPECT_NEAR(ymin, 10 + 126 * (1 - 1.7 / 1.785), 0.006);
}
