// Micro-benchmarks of the library kernels behind hs-tool (docs/performance.md, scripts/bench.sh).
// Every kernel works on fixed inputs (shipped robot files, fixed q), so runs are deterministic:
// the same work every iteration, and the results are checked once before timing.
#include <benchmark/benchmark.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "hstool/analyses/assess.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/info.hpp"
#include "hstool/analyses/manipulability.hpp"
#include "hstool/model/config.hpp"
#include "hstool/model/kinematics.hpp"
#include "hstool/multibody/multibody.hpp"

using namespace hstool;

namespace {

std::string configPath(const std::string& rel) { return std::string(HSTOOL_SOURCE_DIR) + "/" + rel; }

const Scenario& seed000() {
  static const Scenario sc = loadConfig(configPath("configs/robots/seed000-planar3-fixed.json"));
  return sc;
}
const Scenario& ur3e() {
  static const Scenario sc = loadConfig(configPath("configs/robots/ur3e.json"));
  return sc;
}

// seed 000 sec. 4.2: link 3 hit at 0.5 m from j3 by a 50 kg person at 0.5 m/s.
Scenario seed000Impact(const std::string& strategy) {
  Scenario sc = seed000();
  sc.blocks["impact"] =
      Json{{"contact", {{"link", "link3"}, {"distance", 0.5}}}, {"human", {{"mass", 50.0}, {"speed", 0.5}}}, {"strategy", strategy}};
  return sc;
}

// seed 003 posture q1 (configs/scenarios/ur3e-q1.json): [0, -120, -90, -150, -90, 0] deg.
RobotState ur3eQ1() {
  RobotState s = ur3e().state;
  const double deg[] = {0, -120, -90, -150, -90, 0};
  for (int i = 0; i < 6; ++i) s.q[i] = deg[i] * M_PI / 180.0;
  return s;
}

const char* kStrategies[] = {"instant", "hybrid", "rigid"};

void BM_BuildMultibody(benchmark::State& st) {
  const RobotModel& robot = st.range(0) == 0 ? seed000().robot : ur3e().robot;
  st.SetLabel(st.range(0) == 0 ? "seed000-planar3-fixed" : "ur3e");
  for (auto _ : st) {
    Multibody mb(robot);
    benchmark::DoNotOptimize(mb.nu());
  }
}
BENCHMARK(BM_BuildMultibody)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// /0../2: the default integrator (the reduced 2-DOF path for these hits); /3../5: Simbody forced
void BM_ImpactScenario(benchmark::State& st) {
  const std::string strategy = kStrategies[st.range(0) % 3];
  Scenario sc = seed000Impact(strategy);
  if (st.range(0) >= 3) sc.blocks["impact"]["integrator"] = "simbody";
  const ImpactOptions o = parseImpactOptions(sc);
  ImpactResult first = analyseImpact(sc.robot, sc.state, o);
  char label[96];
  std::snprintf(label, sizeof label, "%s %s peak=%.6f N steps=%ld", strategy.c_str(), st.range(0) >= 3 ? "simbody" : "auto",
                first.peak_force_N, first.steps);
  st.SetLabel(label);
  for (auto _ : st) {
    ImpactResult r = analyseImpact(sc.robot, sc.state, o);
    if (r.peak_force_N != first.peak_force_N) st.SkipWithError("non-deterministic peak force");
    benchmark::DoNotOptimize(r.peak_force_N);
  }
  st.counters["steps"] = static_cast<double>(first.steps);
  st.counters["samples"] = static_cast<double>(first.series.t.size());
}
BENCHMARK(BM_ImpactScenario)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

void BM_EffectiveMassJacobian(benchmark::State& st) {
  Multibody mb(ur3e().robot);
  mb.setState(ur3eQ1());
  const Eigen::Vector3d p(0, 0, 0.05);
  for (auto _ : st) {
    Eigen::MatrixXd M = mb.massMatrix();
    Eigen::MatrixXd J = mb.stationJacobian("link6", p);
    benchmark::DoNotOptimize(M.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_EffectiveMassJacobian)->Unit(benchmark::kMicrosecond);

void BM_InfoUr3e(benchmark::State& st) {
  const RobotModel& robot = ur3e().robot;
  const RobotState s = ur3eQ1();
  for (auto _ : st) {
    InfoResult r = analyseInfo(robot, s);
    benchmark::DoNotOptimize(r.mass_matrix.data());
  }
}
BENCHMARK(BM_InfoUr3e)->Unit(benchmark::kMicrosecond);

// Loading and validating the robot file too (what `hs-tool info` does besides start-up and output).
void BM_LoadConfigUr3e(benchmark::State& st) {
  const std::string path = configPath("configs/robots/ur3e.json");
  for (auto _ : st) {
    Scenario sc = loadConfig(path);
    benchmark::DoNotOptimize(sc.robot.joints.data());
  }
}
BENCHMARK(BM_LoadConfigUr3e)->Unit(benchmark::kMicrosecond);

}  // namespace

// issue 19: `hs-tool assess` on a 10,451-sample UR3e trajectory (11 cycles of the shipped pick-and-place,
// configs/scenarios/ur3e-pick-place.csv, 186 candidate points at the default 0.05 m, the 10 regions with a
// transient limit: 19.4 million point x region evaluations). Target (issue 19): <= 10 s for 10,000 samples.
void BM_AssessTrajectory(benchmark::State& st) {
  static const Scenario sc = loadConfig(configPath("configs/scenarios/ur3e-assess.json"));
  static const AssessTrajectory traj = [] {
    const AssessTrajectory one = readAssessTrajectory(configPath("configs/scenarios/ur3e-pick-place.csv"), sc.robot, sc.state);
    AssessTrajectory t = one;
    const double period = one.t_s.back() - one.t_s.front();
    for (int c = 1; c < 11; ++c)
      for (size_t i = 1; i < one.states.size(); ++i) {  // the cycle's first row is the previous one's last
        t.t_s.push_back(one.t_s[i] + c * period);
        t.states.push_back(one.states[i]);
        t.segments.push_back(one.segments[i]);
      }
    return t;
  }();
  const AssessOptions o = parseAssessOptions(sc);
  size_t points = 0;
  for (auto _ : st) {
    const AssessResult r = analyseAssess(sc.robot, o, traj);
    points = r.points.size();
    benchmark::DoNotOptimize(r.max_ratio);
  }
  st.SetLabel(std::to_string(traj.states.size()) + " samples x " + std::to_string(points) + " points x " +
              std::to_string(o.regions.size()) + " regions");
}
BENCHMARK(BM_AssessTrajectory)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();

// issue 7: the 6-DOF indices over a 100k-configuration grid (reused system): Jacobian + Yoshikawa
// (|det J|) + the effective mass along z at the tool, one configuration per iteration.
// issue 22: on the model's own kinematics (hstool/model/kinematics.hpp, what analyseManipulability
// uses on a fixed base); /1 the same on the Simbody Multibody (the issue-7 kernel), and
// BM_ManipulabilityCoreKdl the same on Orocos KDL.
namespace {
/// The grid's configuration k: a 10 x 10 x 10 x 10 x 10 grid over joints 1-5 (joint 6 does not
/// change these indices).
void gridQ(long k, Eigen::VectorXd& q) {
  long i = k % 100000;
  for (int j = 0; j < 5; ++j, i /= 10) q[j] = -3.0 + 0.6 * static_cast<double>(i % 10);
  q[5] = 0;
}
}  // namespace

static void BM_ManipulabilityCore(benchmark::State& st) {
  const Scenario& sc = ur3e();
  const bool simbody = st.range(0) == 1;
  st.SetLabel(simbody ? "Simbody Multibody" : "hstool Kinematics (Eigen)");
  Multibody mb(sc.robot);
  Kinematics kin(sc.robot);
  const int tip = kin.frame("link6");
  Eigen::VectorXd q(6);
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ();
  const std::vector<int> free = {0, 1, 2, 3, 4, 5};  // fixed base: the arm joints are the mobilities
  const Eigen::MatrixXd N = mb.allowedVelocities(free);
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jk;
  long k = 0;
  double acc = 0;
  for (auto _ : st) {
    gridQ(k++, q);
    double w = 0;
    std::optional<double> m;
    if (simbody) {
      mb.setArmQ(q);
      Eigen::MatrixXd J = mb.frameJacobian("link6", Eigen::Vector3d::Zero());  // rows [v; w]
      w = std::abs(J.determinant());
      // the effective mass from the same Jacobian's translational rows and M(q)
      m = effectiveMass(mb.massMatrix(), J.topRows(3), u, mb.allowedVelocities(free));
    } else {
      kin.setArmQ(q);
      kin.frameJacobian(tip, Eigen::Vector3d::Zero(), Jk);
      w = std::abs(Eigen::Matrix<double, 6, 6>(Jk).determinant());
      m = effectiveMass(kin.massMatrix(), Jk.topRows(3), u, N);
    }
    acc += w + m.value_or(0);
    benchmark::DoNotOptimize(acc);
  }
  st.counters["configs_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ManipulabilityCore)->Arg(0)->Arg(1);

namespace {
KDL::Frame kdlFrame(const Transform& X) {
  const Eigen::Matrix3d& R = X.R;
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(X.p.x(), X.p.y(), X.p.z()));
}
/// The KDL chain of a serial RobotModel (as tests/unit/test_kinematics.cpp builds it, where it is
/// cross-checked): the mount, then per joint origin * Motion(axis, q) * post with the child's inertia.
KDL::Chain kdlChain(const RobotModel& r) {
  KDL::Chain c;
  c.addSegment(KDL::Segment("mount", KDL::Joint(KDL::Joint::None), kdlFrame(r.base.mount)));
  for (const Joint& J : r.joints) {
    const Link& L = r.links[static_cast<size_t>(r.linkIndex(J.child))];
    const KDL::Frame F = kdlFrame(J.origin);
    const Eigen::Vector3d a = J.axis.normalized();
    const KDL::Joint kj(J.name, F.p, F.M * KDL::Vector(a.x(), a.y(), a.z()),
                        J.type == JointType::Revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    const Eigen::Matrix3d I = L.inertia.matrix();
    c.addSegment(KDL::Segment(J.child, kj, F * kdlFrame(J.post),
                              KDL::RigidBodyInertia(L.mass, KDL::Vector(L.com.x(), L.com.y(), L.com.z()),
                                                    KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)))));
  }
  return c;
}
}  // namespace

// The same kernel on Orocos KDL 1.5 (ChainJntToJacSolver, ChainDynParam::JntToMass, the drives'
// reflected inertia added to the diagonal as Multibody::massMatrix does), the same effectiveMass.
static void BM_ManipulabilityCoreKdl(benchmark::State& st) {
  const RobotModel& r = ur3e().robot;
  const KDL::Chain chain = kdlChain(r);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  KDL::JntArray qk(6);
  KDL::Jacobian Jk(6);
  KDL::JntSpaceInertiaMatrix Mk(6);
  Eigen::VectorXd q(6), B = Eigen::VectorXd::Zero(6);
  const std::vector<bool> engaged = drivesEngagedByMode(r);
  for (size_t j = 0; j < 6; ++j)
    if (engaged[j] && r.joints[j].drive) B[static_cast<Eigen::Index>(j)] = r.joints[j].drive->reflected_inertia;
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ();
  const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(6, 6);
  long k = 0;
  double acc = 0;
  for (auto _ : st) {
    gridQ(k++, q);
    qk.data = q;
    jac.JntToJac(qk, Jk);
    dyn.JntToMass(qk, Mk);
    const double w = std::abs(Eigen::Matrix<double, 6, 6>(Jk.data).determinant());
    Eigen::MatrixXd M = Mk.data;
    M.diagonal() += B;
    acc += w + effectiveMass(M, Jk.data.topRows(3), u, N).value_or(0);
    benchmark::DoNotOptimize(acc);
  }
  st.counters["configs_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ManipulabilityCoreKdl);

// everything `hs-tool manipulability` reports for one configuration (SVD, dynamic indices, three
// effective masses, g(q), seed 003 objectives) on a reused system
static void BM_ManipulabilityFull(benchmark::State& st) {
  const Scenario& sc = ur3e();
  Multibody mb(sc.robot);
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  RobotState s = sc.state;
  s.q << 0, -2 * M_PI / 3, -M_PI / 2, -5 * M_PI / 6, -M_PI / 2, 0;
  for (auto _ : st) benchmark::DoNotOptimize(analyseManipulability(mb, s, o).F);
  st.counters["configs_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ManipulabilityFull);

// seed 003's null-space posture optimizer: 200 iterations from q1 on the UR3e on SCOUT (the
// tolerance is set to 0 so that every run does all 200); per-iteration time = time / 200
static void BM_OptimizerIterations(benchmark::State& st) {
  static const Scenario sc = loadConfig(configPath("configs/scenarios/ur3e-scout-optimize.json"));
  ManipulabilityOptions o = parseManipulabilityOptions(sc);
  OptimizeOptions oo;
  oo.max_iterations = 200;
  oo.tolerance = 0;
  for (auto _ : st) benchmark::DoNotOptimize(optimizePosture(sc.robot, sc.state, o, oo).iterations);
  st.counters["iterations_per_s"] = benchmark::Counter(200.0 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OptimizerIterations)->Unit(benchmark::kMillisecond);

// issue 22: the seed-001 case on the Simbody path (configs/scenarios/seed001-config1-solid.json: a
// base driven at 0.2 m/s into a barrier, compliant joints), the whole analysis as `hs-tool impact`
// runs it after parsing; compare with bench/scipy_seed001.py --repeat (scripts/bench.sh, section g)
static void BM_ImpactSeed001Simbody(benchmark::State& st) {
  static const Scenario sc = loadConfig(configPath("configs/scenarios/seed001-config1-solid.json"));
  const ImpactOptions o = parseImpactOptions(sc);
  ImpactResult first = analyseImpact(sc.robot, sc.state, o);
  char label[96];
  std::snprintf(label, sizeof label, "peak=%.9g N first_peak=%.9g N steps=%ld", first.peak_force_N, first.first_peak_N, first.steps);
  st.SetLabel(label);
  for (auto _ : st) {
    ImpactResult r = analyseImpact(sc.robot, sc.state, o);
    if (r.peak_force_N != first.peak_force_N) st.SkipWithError("non-deterministic peak force");
    benchmark::DoNotOptimize(r.peak_force_N);
  }
  st.counters["steps"] = static_cast<double>(first.steps);
  st.counters["samples"] = static_cast<double>(first.series.t.size());
}
BENCHMARK(BM_ImpactSeed001Simbody)->Unit(benchmark::kMillisecond);
