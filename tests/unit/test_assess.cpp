// Issue 19: `hs-tool assess` against closed forms derived here by hand (a planar 2R arm whose M(q)
// and J(q) are written out below), the exact speed scaling of the A.3 ratio, the finite-difference
// error bound, and the candidate points' geometry.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "hstool/analyses/assess.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

using namespace hstool;

namespace {

// A file per test (ctest runs the tests as parallel processes: a shared name would race).
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "hstool-" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-" + name;
  std::ofstream(path) << text;
  return path;
}

std::string sourcePath(const std::string& rel) { return std::string(HSTOOL_SOURCE_DIR) + "/" + rel; }

// A planar 2R arm in the xy plane (joints about z, no gravity): link 1 a point mass m1 at a1 on its
// x axis with izz I1 (a thin rod's tensor: iyy = izz, ixx = 0; only izz acts in the plane), joint 2 at l1; link 2 a point mass m2 at a2
// with izz I2 and a rod shape of length 0.6 m (geometry). The candidate points of link 2 at spacing 0.3 m are link2/rod0..2 at d = 0, 0.3,
// 0.6 m; the test keeps the tip rod2 only.
const char* k2R = R"({
  "format": "hs-tool/scenario/1", "name": "2r-assess",
  "robot": {
    "format": "hs-tool/robot/1", "name": "2r",
    "links": [ {"name": "link1", "mass": 2.0, "com": [0.4, 0, 0], "inertia": {"iyy": 0.05, "izz": 0.05}},
               {"name": "link2", "mass": 1.5, "com": [0.3, 0, 0], "inertia": {"iyy": 0.02, "izz": 0.02},
                "shape": {"type": "rod", "length": 0.6}} ],
    "joints": [ {"name": "j1", "parent": "base", "child": "link1"},
                {"name": "j2", "parent": "link1", "child": "link2", "origin": {"xyz": [0.8, 0, 0]}} ]
  },
  "q": [0.3, 0.7],
  "qdot": [0.4, -0.9],
  "assess": {"spacing_m": 0.3, "regions": ["hand-fingers"], "exclude_links": ["link1"],
             "exclude_points": ["link2/rod0", "link2/rod1"]}
})";
constexpr double m1 = 2.0, a1 = 0.4, I1 = 0.05, l1 = 0.8, m2 = 1.5, a2 = 0.3, I2 = 0.02, d = 0.6;

// hand derivation (Lagrange, point masses plus their izz): with c2 = cos q2,
//   M11 = I1 + m1 a1^2 + I2 + m2 (l1^2 + a2^2 + 2 l1 a2 c2), M12 = I2 + m2 (a2^2 + l1 a2 c2), M22 = I2 + m2 a2^2
Eigen::Matrix2d massMatrix2R(double q2) {
  const double c2 = std::cos(q2);
  Eigen::Matrix2d M;
  M(0, 0) = I1 + m1 * a1 * a1 + I2 + m2 * (l1 * l1 + a2 * a2 + 2 * l1 * a2 * c2);
  M(0, 1) = M(1, 0) = I2 + m2 * (a2 * a2 + l1 * a2 * c2);
  M(1, 1) = I2 + m2 * a2 * a2;
  return M;
}
// the point at d on link 2: p = l1 (c1, s1) + d (c12, s12), so J = dp/dq
Eigen::Matrix2d jacobian2R(double q1, double q2) {
  Eigen::Matrix2d J;
  J << -l1 * std::sin(q1) - d * std::sin(q1 + q2), -d * std::sin(q1 + q2), l1 * std::cos(q1) + d * std::cos(q1 + q2), d * std::cos(q1 + q2);
  return J;
}

AssessResult run(const Scenario& sc, const AssessTrajectory& tr) { return analyseAssess(sc.robot, parseAssessOptions(sc), tr); }

/// The shipped trajectory rewritten with time scaled by 1/s and velocities by s (t' = t / s, qdot' = s qdot);
/// `with_qdot` false drops the qdot columns (the velocities are then differenced).
std::string scaledCsv(const std::string& path, double s, bool with_qdot) {
  std::ifstream in(path);
  std::string line, out;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  auto keep = [&](size_t c) { return with_qdot || head[c].rfind("qdot_", 0) != 0; };
  for (size_t c = 0; c < head.size(); ++c)
    if (keep(c)) out += (out.empty() ? "" : ",") + head[c];
  out += "\n";
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string row;
    size_t c = 0;
    for (std::string cell; std::getline(ls, cell, ','); ++c) {
      if (!keep(c)) continue;
      char buf[64];
      if (head[c] == "t_s")
        std::snprintf(buf, sizeof buf, "%.17g", std::stod(cell) / s);
      else if (head[c].rfind("qdot_", 0) == 0)
        std::snprintf(buf, sizeof buf, "%.17g", std::stod(cell) * s);
      else
        std::snprintf(buf, sizeof buf, "%s", cell.c_str());
      row += (row.empty() ? "" : ",") + std::string(buf);
    }
    out += row + "\n";
  }
  return out;
}

/// The 2R scenario with its JSON edited (arrays and objects, which --set cannot set).
std::string edited(const std::string& name, const std::function<void(Json&)>& edit) {
  Json doc = Json::parse(k2R);
  edit(doc);
  return writeTemp(name, doc.dump());
}

std::string inputError(const std::function<void(Json&)>& edit) {
  try {
    const Scenario sc = loadConfig(edited("bad.json", edit));
    AssessOptions o = parseAssessOptions(sc);
    contactPoints(sc.robot, o);
  } catch (const InputError& e) {
    return e.pointer() + ": " + e.message();
  }
  return "";
}

}  // namespace

// Acceptance: one sample, one point, one region by hand. m_R = 1 / (u^T J M^-1 J^T u) (ISO/TS 15066 A.3
// with Khatib's operational-space mass), u the worst normal (below), v = J qdot; mu = (1/m_H + 1/m_R)^-1;
// v_max = F / sqrt(mu k) with hand/fingers F = 280 N, k = 75 N/mm, m_H = 0.6 kg (Tables A.2, A.3).
TEST(Assess, HandCheckOneSampleOnePointOneRegion) {
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  const AssessResult res = run(sc, scenarioTrajectory(sc));
  ASSERT_EQ(res.points.size(), 1u);
  EXPECT_EQ(res.points[0].name, "link2/rod2");
  EXPECT_NEAR(res.points[0].xyz_link.x(), d, 1e-15);
  ASSERT_EQ(res.regions.size(), 1u);
  const double q1 = 0.3, q2 = 0.7;
  const Eigen::Vector2d qd(0.4, -0.9);
  const Eigen::Matrix2d M = massMatrix2R(q2), J = jacobian2R(q1, q2);
  const Eigen::Vector2d v = J * qd;
  const double mH = 0.6, F = 280, k = 75e3;
  // the worst normal of a bare point: with P = J M^-1 J^T and Q = P + E/m_H, mu(n) = 1/(n^T Q n), so the
  // ratio (v.n) sqrt(k) / (F sqrt(n^T Q n)) is largest at n ∝ Q^-1 v (Cauchy-Schwarz); the point moves
  // in the plane, so the 2 x 2 blocks suffice (the z row of the mobility is 0 and v_z = 0)
  const Eigen::Matrix2d P = J * M.inverse() * J.transpose(), Q = P + Eigen::Matrix2d::Identity() / mH;
  const Eigen::Vector2d u = (Q.inverse() * v).normalized();
  const double mR = 1.0 / u.dot(P * u);
  const double mu = 1.0 / (1.0 / mH + 1.0 / mR), vmax = F / std::sqrt(mu * k), speed = v.dot(u);
  EXPECT_NEAR(speed / vmax, std::sqrt(v.dot(Q.inverse() * v)) * std::sqrt(k) / F, 1e-12);  // the maximum's closed form
  const Eigen::Vector2d uv = v.normalized();                                               // the velocity direction is lower
  EXPECT_LT(v.norm() / (F / std::sqrt(k / (1.0 / mH + uv.dot(P * uv)))), speed / vmax);
  const AssessRow& w = res.worst;
  ASSERT_EQ(w.sample, 0);
  EXPECT_NEAR(w.speed_m_per_s, speed, 1e-9);
  EXPECT_NEAR(w.normal_world.x(), u.x(), 1e-9);
  EXPECT_NEAR(w.normal_world.y(), u.y(), 1e-9);
  ASSERT_TRUE(w.m_R_kg.has_value());
  EXPECT_NEAR(*w.m_R_kg, mR, 1e-9);
  EXPECT_NEAR(w.limit.mu_kg, mu, 1e-9);
  EXPECT_NEAR(*w.limit.v_max_bare, vmax, 1e-9);
  EXPECT_NEAR(*w.limit.v_max, vmax, 1e-9);
  EXPECT_NEAR(w.ratio, speed / vmax, 1e-9);
  EXPECT_NEAR(w.energy_J, 0.5 * mu * speed * speed, 1e-9);
  EXPECT_NEAR(*w.limit.energy_limit_J, F * F / (2 * k), 1e-9);  // A.3: 1/2 mu v_max^2 = F^2 / (2k)
  ASSERT_TRUE(res.speed_scale_factor.has_value());
  EXPECT_NEAR(*res.speed_scale_factor, vmax / speed, 1e-9);
  // a fixed normal: speed = v . n, m_R along n
  const Scenario sc2 = loadConfig(edited("2r-n.json", [](Json& j) { j["assess"]["normal_world"] = {{"link2", {0, 1, 0}}}; }));
  const AssessRow& w2 = run(sc2, scenarioTrajectory(sc2)).worst;
  const Eigen::Vector2d n(0, 1);
  const double mR2 = 1.0 / n.dot(J * M.inverse() * J.transpose() * n), mu2 = 1.0 / (1.0 / mH + 1.0 / mR2);
  EXPECT_NEAR(w2.speed_m_per_s, std::max(0.0, v.dot(n)), 1e-9);
  EXPECT_NEAR(*w2.m_R_kg, mR2, 1e-9);
  EXPECT_NEAR(*w2.limit.v_max, F / std::sqrt(mu2 * k), 1e-9);
}

// Acceptance: ratio = speed / v_max with v_max independent of the speed (m_R depends on q only), so
// the trajectory run s times faster (t' = t / s, qdot' = s qdot) has max ratio s max_ratio = 1. The real
// code twice: on the shipped CSV, then on the rewritten one.
TEST(Assess, ScalingFactorMakesTheMaxRatioOne) {
  const Scenario sc = loadConfig(sourcePath("configs/scenarios/ur3e-assess.json"));
  const std::string csv = sourcePath("configs/scenarios/ur3e-pick-place.csv");
  for (bool with_qdot : {true, false}) {
    const std::string base = with_qdot ? csv : writeTemp("q-only.csv", scaledCsv(csv, 1.0, false));
    const AssessResult a = run(sc, readAssessTrajectory(base, sc.robot, sc.state));
    ASSERT_TRUE(a.speed_scale_factor.has_value());
    EXPECT_GT(a.max_ratio, 1.0);  // the shipped motion violates (the example needs slowing)
    const double s = *a.speed_scale_factor;
    const std::string scaled = writeTemp(with_qdot ? "scaled.csv" : "scaled-q.csv", scaledCsv(csv, s, with_qdot));
    const AssessResult b = run(sc, readAssessTrajectory(scaled, sc.robot, sc.state));
    EXPECT_NEAR(b.max_ratio, 1.0, 1e-6) << (with_qdot ? "qdot columns" : "central differences");
    EXPECT_EQ(b.velocity_source.rfind(with_qdot ? "qdot" : "central", 0), 0u);
    EXPECT_FALSE(b.any_violation() && b.max_ratio > 1 + 1e-6);
  }
}

// Without qdot columns the velocities are central differences of q; for q_j = A_j sin(w_j t + p_j):
// |qdot_fd - qdot| <= h^2 / 6 max|q'''| = h^2 A w^3 / 6 inside, h / 2 max|q''| = h A w^2 / 2 at the two
// ends (Taylor). The point's speed |J qdot| then errs by at most |J|_F |qdot_fd - qdot|.
TEST(Assess, CentralDifferencesWithinTheirErrorBound) {
  const double A[2] = {0.5, 0.4}, w[2] = {2.0, 3.0}, p[2] = {0.3, 1.1}, h = 0.01;
  auto q = [&](int j, double t) { return A[j] * std::sin(w[j] * t + p[j]); };
  auto qd = [&](int j, double t) { return A[j] * w[j] * std::cos(w[j] * t + p[j]); };
  for (bool with_qdot : {false, true}) {
    std::string text = with_qdot ? "t_s,q_j1,q_j2,qdot_j1,qdot_j2\n" : "t_s,q_j1,q_j2\n";
    const int n = 201;
    for (int i = 0; i < n; ++i) {
      char buf[200];
      const double t = i * h;
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", t, q(0, t), q(1, t));
      text += buf;
      if (with_qdot) {
        std::snprintf(buf, sizeof buf, ",%.17g,%.17g", qd(0, t), qd(1, t));
        text += buf;
      }
      text += "\n";
    }
    // a fixed normal (world y): the speed is max(0, v_y), whose error is at most |J| |qdot_fd - qdot| too
    const Scenario sc = loadConfig(edited("2r-ny.json", [](Json& j) { j["assess"]["normal_world"] = {{"link2", {0, 1, 0}}}; }));
    const AssessTrajectory tr = readAssessTrajectory(writeTemp(with_qdot ? "sin-qd.csv" : "sin.csv", text), sc.robot, sc.state);
    EXPECT_EQ(tr.velocity_source.rfind(with_qdot ? "qdot columns" : "central differences", 0), 0u);
    const AssessResult res = run(sc, tr);
    ASSERT_EQ(res.per_sample.size(), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double t = tr.t_s[static_cast<size_t>(i)];
      const Eigen::Matrix2d J = jacobian2R(q(0, t), q(1, t));
      const double exact = std::max(0.0, (J * Eigen::Vector2d(qd(0, t), qd(1, t))).y());
      double dq = 0;  // the bound of |qdot_fd - qdot|
      for (int j = 0; j < 2; ++j) {
        const double e = i == 0 || i == n - 1 ? h * A[j] * w[j] * w[j] / 2 : h * h * A[j] * std::pow(w[j], 3) / 6;
        dq += e * e;
      }
      const double bound = with_qdot ? 1e-12 : J.norm() * std::sqrt(dq) + 1e-12;
      EXPECT_NEAR(res.per_sample[static_cast<size_t>(i)].worst.speed_m_per_s, exact, bound) << "t = " << t;
    }
  }
}

TEST(Assess, CentralDifferencesOneSidedAtTheEnds) {
  const std::vector<double> t = {0, 0.1, 0.3, 0.4};
  std::vector<Eigen::VectorXd> q;
  for (double x : t) q.push_back(Eigen::VectorXd::Constant(1, x * x));  // q = t^2
  const auto d = centralDifferences(t, q);
  EXPECT_NEAR(d[0][0], (0.01 - 0) / 0.1, 1e-15);     // forward
  EXPECT_NEAR(d[1][0], 2 * 0.1, 1e-14);              // the three-point formula at unequal steps: exact, q' = 2t
  EXPECT_NEAR(d[3][0], (0.16 - 0.09) / 0.1, 1e-14);  // backward
}

// The candidate points lie on their shape (closed forms in the shape's own frame: the link-frame points
// mapped back by origin^-1), with the counts of docs/formats.md.
TEST(Assess, PointsLieOnTheirShapes) {
  const Transform origin = Transform::fromXyzRpy(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(0.3, -0.5, 1.2));
  const double h = 0.05;
  Shape rod;
  rod.type = ShapeType::Rod;
  rod.length = 0.42;
  Shape cyl;
  cyl.type = ShapeType::Cylinder;
  cyl.length = 0.3;
  cyl.radius = 0.06;
  Shape tube = cyl;
  tube.type = ShapeType::HollowCylinder;
  tube.inner_radius = 0.04;
  Shape box;
  box.type = ShapeType::Box;
  box.size = Eigen::Vector3d(0.2, 0.1, 0.07);
  Shape ball;
  ball.type = ShapeType::Sphere;
  ball.radius = 0.08;
  for (Shape* s : {&rod, &cyl, &tube, &box, &ball}) s->origin = origin;
  auto local = [&](const Shape& s) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : shapeContactPoints(s, h)) out.push_back(origin.inverse().apply(p));
    return out;
  };
  const auto r = local(rod);
  ASSERT_EQ(r.size(), 10u);  // ceil(0.42 / 0.05) = 9 intervals
  for (size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r[i].x(), 0.42 * static_cast<double>(i) / 9, 1e-12);
    EXPECT_NEAR(r[i].tail<2>().norm(), 0, 1e-12);
  }
  for (const Shape* s : {&cyl, &tube}) {
    bool side = false, cap = false;
    for (const auto& p : local(*s)) {
      const double rho = p.tail<2>().norm();
      EXPECT_GE(p.x(), -1e-12);
      EXPECT_LE(p.x(), s->length + 1e-12);
      const bool on_side = std::abs(rho - s->radius) < 1e-12;
      const bool on_cap =
          (std::abs(p.x()) < 1e-12 || std::abs(p.x() - s->length) < 1e-12) && rho <= s->radius + 1e-12 && rho >= s->inner_radius - 1e-12;
      EXPECT_TRUE(on_side || on_cap) << p.transpose();
      side = side || (on_side && p.x() > 1e-3 && p.x() < s->length - 1e-3);
      cap = cap || (on_cap && rho < s->radius - 1e-3);
    }
    EXPECT_TRUE(side && cap);
  }
  const auto b = local(box);
  int corners = 0;
  for (const auto& p : b) {
    const Eigen::Vector3d u = (2 * p.array() / box.size.array()).abs();
    EXPECT_NEAR(u.maxCoeff(), 1, 1e-12) << p.transpose();  // on a face
    EXPECT_LE(u.maxCoeff(), 1 + 1e-12);
    corners += (u.array() > 1 - 1e-12).all() ? 1 : 0;
  }
  EXPECT_EQ(corners, 8);
  // 4 x 2 x 2 intervals: (5 x 3 x 3) grid less its 3 x 1 x 1 interior
  EXPECT_EQ(b.size(), 5u * 3 * 3 - 3 * 1 * 1);
  const auto sp = local(ball);
  EXPECT_EQ(sp.size(), static_cast<size_t>(std::max(14.0, std::ceil(4 * M_PI * 0.08 * 0.08 / (h * h)))));
  for (const auto& p : sp) EXPECT_NEAR(p.norm(), 0.08, 1e-12);
  EXPECT_NEAR(sp.front().z(), 0.08, 1e-12);  // the poles
  EXPECT_NEAR(sp.back().z(), -0.08, 1e-12);
  // identity origin: the placement of docs/formats.md "Shapes" (rods along x from 0, boxes centred)
  Shape rod0 = rod;
  rod0.origin = Transform();
  EXPECT_NEAR(shapeContactPoints(rod0, h).back().x(), 0.42, 1e-15);
}

TEST(Assess, LinksWithoutShapeAreReportedNotCovered) {
  const Scenario sc = loadConfig(edited("2r-all.json", [](Json& j) {
    j["assess"].erase("exclude_links");
    j["assess"].erase("exclude_points");
  }));
  const AssessResult res = run(sc, scenarioTrajectory(sc));
  ASSERT_EQ(res.links_not_covered.size(), 1u);
  EXPECT_EQ(res.links_not_covered[0], "link1");
  ASSERT_FALSE(res.warnings.empty());
  EXPECT_NE(res.warnings[0].find("unsafe side"), std::string::npos);
  EXPECT_EQ(res.points.size(), 3u);
}

TEST(Assess, DefaultRegionsAreThoseWithATransientLimit) {
  const AssessOptions o = parseAssessOptions(loadConfig(edited("2r-default.json", [](Json& j) { j["assess"].erase("regions"); })));
  EXPECT_EQ(o.regions.size(), 10u);  // 12 less skull/forehead and face (ISO/TS 15066 Table A.2)
  for (const auto* b : o.regions) EXPECT_TRUE(b->transientPermitted()) << b->id;
}

TEST(Assess, RegionsPerLink) {
  const AssessOptions o = parseAssessOptions(loadConfig(edited("2r-regions.json", [](Json& j) {
    j["assess"]["regions"] = Json::parse(R"({"*": ["chest"], "link2": ["hand-fingers", "lower-arm-wrist"]})");
  })));
  ASSERT_EQ(o.regions.size(), 3u);  // the standard's order: chest, lower arm, hand
  EXPECT_EQ(o.regions[0]->id, "chest");
  EXPECT_EQ(o.link_regions.at("link1"), std::vector<int>({0}));
  EXPECT_EQ(o.link_regions.at("link2"), std::vector<int>({1, 2}));
}

TEST(Assess, BadInputNamesThePath) {
  EXPECT_EQ(inputError([](Json& j) { j["assess"]["spacing_m"] = 0; }), "/assess/spacing_m: must be > 0 (got 0)");
  EXPECT_EQ(inputError([](Json& j) { j["assess"]["spacing_m"] = -0.1; }), "/assess/spacing_m: must be > 0 (got -0.1)");
  EXPECT_NE(inputError([](Json& j) {
              j["assess"]["regions"][0] = "skull-forehead";
            }).find("/assess/regions/0: no transient contact is permitted"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) { j["assess"]["regions"][0] = "face"; }).find("/assess/regions/0: no transient contact"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) { j["assess"]["regions"][0] = "chst"; }).find("/assess/regions/0: unknown body region 'chst'"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) {
              j["assess"]["regions"] = {{"link9", {"chest"}}};
            }).find("/assess/regions/link9: unknown link 'link9'"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) { j["assess"]["exclude_links"][0] = "lnk1"; }).find("/assess/exclude_links/0: unknown link 'lnk1'"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) {
              j["assess"]["exclude_points"][0] = "link2/rod9";
            }).find("/assess/exclude_points/0: no candidate point 'link2/rod9'"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) {
              j["assess"]["normal_world"] = {{"link2", {0, 2, 0}}};
            }).find("/assess/normal_world/link2: must be a unit vector"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) { j["assess"]["spacing_m"] = 1e-7; }).find("/assess/spacing_m: link 'link2' would have more than"),
            std::string::npos);
  EXPECT_NE(inputError([](Json& j) { j["assess"]["spcing_m"] = 1; }).find("spcing_m"), std::string::npos);
  // trajectories: file and line
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  auto trajError = [&](const std::string& name, const std::string& text) {
    try {
      readAssessTrajectory(writeTemp(name, text), sc.robot, sc.state);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(trajError("cols.csv", "t_s,q_j1,q_x\n0,0,0\n").find("cols.csv: line 1: unknown column 'q_x'"), std::string::npos);
  EXPECT_NE(trajError("miss.csv", "t_s,q_j1\n0,0\n").find("miss.csv: line 1: missing column q_j2"), std::string::npos);
  EXPECT_NE(trajError("not.csv", "q_j1,q_j2\n0,0\n1,1\n").find("line 1: assess needs a t_s column"), std::string::npos);
  EXPECT_NE(trajError("half.csv", "t_s,q_j1,q_j2,qdot_j1\n0,0,0,0\n").find("qdot_<joint> for every joint or for none (1 of 2"),
            std::string::npos);
  EXPECT_NE(trajError("same.csv", "t_s,q_j1,q_j2\n0,0,0\n0,1,1\n").find("same.csv: line 3: t_s must increase"), std::string::npos);
  EXPECT_NE(trajError("one.csv", "t_s,q_j1,q_j2\n0,0,0\n").find("one row and no qdot columns"), std::string::npos);
}

TEST(Assess, SameInputSameBytes) {
  const Scenario sc = loadConfig(sourcePath("configs/scenarios/ur3e-assess.json"));
  const AssessTrajectory tr = readAssessTrajectory(sourcePath("configs/scenarios/ur3e-pick-place.csv"), sc.robot, sc.state);
  EXPECT_EQ(toJsonText(toJson(run(sc, tr))), toJsonText(toJson(run(sc, tr))));
}

// Review fixes (issue 19): what can make a ratio too low is said in the output, and the safe-side rules.
// ISO/TS 15066 A.3's own m_R = M/2 + m_L by hand for the 2R arm: M = 2 + 1.5 = 3.5 kg (both links move),
// no payload: 1.75 kg; its ratio at the tip with hand/fingers (m_H 0.6 kg, F 280 N, k 75 N/mm).
TEST(Assess, IsoSimpleMassBesideTheEffectiveMass) {
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  const AssessResult res = run(sc, scenarioTrajectory(sc));
  EXPECT_DOUBLE_EQ(res.m_R_iso_simple_kg, 1.75);
  const double mu = 1.0 / (1.0 / 0.6 + 1.0 / 1.75), vmax = 280 / std::sqrt(mu * 75e3);
  // with a constant m_R the worst normal is the velocity direction: the whole speed |v| = |J qdot|
  const double speed = (jacobian2R(0.3, 0.7) * Eigen::Vector2d(0.4, -0.9)).norm();
  EXPECT_NEAR(res.worst.ratio_iso_simple_m_R, speed / vmax, 1e-12);
  EXPECT_NEAR(res.max_ratio_iso_simple_m_R, speed / vmax, 1e-12);  // one point, one sample
}

TEST(Assess, WarnsWhatCanMakeTheRatiosTooLow) {
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  const AssessResult res = run(sc, scenarioTrajectory(sc));
  auto has = [&](const std::string& s) {
    for (const auto& w : res.warnings)
      if (w.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("joints 'j1', 'j2' have no drive")) << "no-drive";      // m_R without rotor inertia
  EXPECT_TRUE(has("the pressure limits are not checked")) << "pressure";  // no contact area
  EXPECT_FALSE(has("the contact normal is the point's velocity direction")) << "a bare point takes the worst normal";
  EXPECT_FALSE(has("differenced")) << "the scenario's qdot is given";
  // with a drive on each joint and a contact area the first two go
  const Scenario sd = loadConfig(edited("2r-drive.json", [](Json& j) {
    for (auto& jt : j["robot"]["joints"]) jt["drive"] = Json{{"reflected_inertia", 0.1}};
    j["assess"]["contact_area_cm2"] = 1.0;
  }));
  const AssessResult rd = run(sd, scenarioTrajectory(sd));
  for (const auto& w : rd.warnings) {
    EXPECT_EQ(w.find("have no drive"), std::string::npos) << w;
    EXPECT_EQ(w.find("pressure limits are not checked"), std::string::npos) << w;
  }
}

// The three-point formula is exact for a quadratic at any steps: q = 3 t^2 - 2 t, q' = 6 t - 2 (hand).
TEST(Assess, CentralDifferencesExactForAQuadraticAtUnequalSteps) {
  const std::vector<double> t = {0.0, 0.1, 0.35, 0.4, 1.0};
  std::vector<Eigen::VectorXd> q;
  for (double x : t) q.push_back(Eigen::VectorXd::Constant(1, 3 * x * x - 2 * x));
  const auto d = centralDifferences(t, q);
  for (size_t i = 1; i + 1 < t.size(); ++i) EXPECT_NEAR(d[i](0), 6 * t[i] - 2, 1e-12) << i;
}

// A covered link's points are on the cover's outer surface; the tool point is bare unless tool_cover.
TEST(Assess, CoveredPointsOnTheCoverSurfaceToolBareByDefault) {
  auto covered = [](Json& j) {
    j["robot"]["links"][1]["cover"] = Json{{"thickness", 0.02}, {"stiffness", 5000}, {"damping", 10}};
    j["robot"]["tool"] = Json{{"link", "link2"}, {"xyz", {0.6, 0, 0}}};
    j["assess"].erase("exclude_points");
  };
  const Scenario sc = loadConfig(edited("2r-cover.json", covered));
  const AssessOptions o = parseAssessOptions(sc);
  const ContactPointSet set = contactPoints(sc.robot, o);
  // the 0.6 m rod under a 0.02 m cover: a cylinder of radius 0.02 from x = -0.02 to 0.62 (hand)
  bool tool_seen = false;
  for (const auto& p : set.points) {
    if (p.kind == "tool") {
      tool_seen = true;
      EXPECT_FALSE(p.use_cover);
      continue;
    }
    EXPECT_TRUE(p.use_cover) << p.name;
    EXPECT_GE(p.xyz_link.x(), -0.02 - 1e-12) << p.name;
    EXPECT_LE(p.xyz_link.x(), 0.62 + 1e-12) << p.name;
    const double rho = std::hypot(p.xyz_link.y(), p.xyz_link.z());
    const bool side = rho > 0.02 - 1e-12, cap = std::abs(p.xyz_link.x() + 0.02) < 1e-12 || std::abs(p.xyz_link.x() - 0.62) < 1e-12;
    EXPECT_TRUE(side || cap) << p.name;
    EXPECT_LE(rho, 0.02 + 1e-12) << p.name;
  }
  EXPECT_TRUE(tool_seen);
  bool warned = false;
  for (const auto& w : run(sc, scenarioTrajectory(sc)).warnings)
    warned = warned || w.find("on covered points the contact normal is the point's velocity direction") != std::string::npos;
  EXPECT_TRUE(warned);
  Json j = Json::parse(k2R);
  covered(j);
  j["assess"]["tool_cover"] = true;
  const Scenario st = loadConfig(writeTemp("2r-toolcover.json", j.dump()));
  for (const auto& p : contactPoints(st.robot, parseAssessOptions(st)).points)
    if (p.kind == "tool") {
      EXPECT_TRUE(p.use_cover);
    }
}

TEST(Assess, NonFiniteVelocityIsAnAnalysisError) {
  const Scenario sc = loadConfig(writeTemp("2r.json", k2R));
  AssessTrajectory tr = scenarioTrajectory(sc);
  tr.states[0].qdot(0) = 1e300;  // |v| overflows
  EXPECT_THROW(run(sc, tr), AnalysisError);
}
