// admittance (seed 003 sec. 3): see admittance.hpp. docs/validation.md has the checks and what was
// read into the paper's garbled parts (eq. 22's gate, Figure 4's output peaks).
#include "hstool/analyses/admittance.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool {

// Table 1 of seed 003 (rows v_h NB..PB, columns F_h NB..PB); 0 VS, 1 S, 2 M, 3 B, 4 VB.
const std::array<std::array<int, 7>, 7> kFuzzyRuleTable = {{
    {0, 0, 1, 2, 3, 4, 4},  // v NB
    {0, 1, 1, 2, 3, 4, 4},  // v NM
    {1, 1, 2, 3, 4, 3, 3},  // v NS
    {2, 2, 3, 4, 3, 2, 2},  // v ZO
    {3, 3, 4, 3, 2, 1, 1},  // v PS
    {4, 4, 3, 2, 1, 1, 0},  // v PM
    {4, 4, 3, 2, 1, 0, 0},  // v PB
}};

const char* fuzzyClassName(int c) {
  static const char* n[] = {"VS", "S", "M", "B", "VB"};
  return n[std::clamp(c, 0, 4)];
}

namespace {
// memberships of the seven sets NB..PB with peaks at (i - 3) * spacing; the outer sets are shoulders
std::array<double, 7> memberships(double x, double spacing) {
  std::array<double, 7> mu{};
  for (int i = 0; i < 7; ++i) {
    const double p = (i - 3) * spacing;
    if ((i == 0 && x <= p) || (i == 6 && x >= p)) mu[static_cast<size_t>(i)] = 1;
    else mu[static_cast<size_t>(i)] = std::max(0.0, 1 - std::abs(x - p) / spacing);
  }
  return mu;
}
}  // namespace

double FuzzyDamping::operator()(double v, double F) const {
  const auto mv = memberships(v, velocity_spacing_m_s), mf = memberships(F, force_spacing_N);
  std::array<double, 5> mc{};
  for (size_t i = 0; i < 7; ++i) {
    if (mv[i] == 0) continue;
    for (size_t j = 0; j < 7; ++j) {
      const double w = std::min(mv[i], mf[j]);  // AND = min
      auto& c = mc[static_cast<size_t>(kFuzzyRuleTable[i][j])];
      c = std::max(c, w);                        // rules with the same class: max
    }
  }
  double num = 0, den = 0;
  for (int k = 0; k < 5; ++k) {
    num += mc[static_cast<size_t>(k)] * peak(k);
    den += mc[static_cast<size_t>(k)];
  }
  double C = den > 0 ? num / den : peak(2);
  if (!std::isfinite(C)) {  // the sum overflowed (peaks near the largest double): weights first
    C = 0;
    for (int k = 0; k < 5; ++k) C += mc[static_cast<size_t>(k)] / den * peak(k);
  }
  return std::clamp(C, C_min, C_max);  // eq. 8, eq. 7's range
}

double virtualMass(double C, const AdmittanceParams& p) {
  if (C <= p.C0) return p.beta * C;
  return p.beta * (1 - p.epsilon * (1 - std::exp(-p.mu * (C - p.C0)))) * C;  // eq. 6
}

const char* toString(AdmittanceMethod m) {
  switch (m) {
    case AdmittanceMethod::I: return "I";
    case AdmittanceMethod::II: return "II";
    case AdmittanceMethod::III: return "III";
    default: return "IV";
  }
}
const char* describe(AdmittanceMethod m) {
  switch (m) {
    case AdmittanceMethod::I: return "constant admittance (C = C0, M = beta C0)";
    case AdmittanceMethod::II: return "fuzzy damping, constant mass";
    case AdmittanceMethod::III: return "fuzzy damping, virtual mass of eq. 6";
    default: return "fuzzy damping, eq. 6 mass, observer velocity feed-forward (eq. 14, 21-23)";
  }
}

Eigen::Vector3d AdmittanceInput::at(double time) const {
  if (t.empty()) return Eigen::Vector3d::Zero();
  if (time <= t.front()) return value.front();
  if (time >= t.back()) return value.back();
  auto it = std::upper_bound(t.begin(), t.end(), time);
  const size_t k = static_cast<size_t>(it - t.begin());
  const double a = (time - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - a) * value[k - 1] + a * value[k];
}

AdmittanceInput readAdmittanceCsv(const std::string& path, bool velocity) {
  const std::vector<std::string> want = velocity ? std::vector<std::string>{"vx_m_s", "vy_m_s", "vz_m_s"}
                                                 : std::vector<std::string>{"Fx_N", "Fy_N", "Fz_N"};
  // the one CSV reader (bounded, strict decimal cells, byte-order mark dropped); its row cap is ours
  CsvReader csv(path, "t_s," + want[0] + "," + want[1] + "," + want[2], kAdmittanceMaxCsvRows);
  const std::vector<std::string>& header = csv.header();
  int tc = -1;
  std::array<int, 3> vc{-1, -1, -1};
  for (size_t c = 0; c < header.size(); ++c) {
    int* slot = nullptr;
    if (header[c] == "t_s") slot = &tc;
    for (size_t k = 0; k < 3; ++k)
      if (header[c] == want[k]) slot = &vc[k];
    if (!slot) csv.fail("unknown column '" + header[c] + "'; expected t_s, " + want[0] + ", " + want[1] + ", " + want[2]);
    if (*slot >= 0) csv.fail("column '" + header[c] + "' appears twice");
    *slot = static_cast<int>(c);
  }
  if (tc < 0) csv.fail("missing column t_s");
  if (vc[0] < 0 && vc[1] < 0 && vc[2] < 0) csv.fail("no value column: give " + want[0] + ", " + want[1] + " and/or " + want[2]);
  AdmittanceInput in;
  in.inverse = velocity;
  in.description = std::string(velocity ? "hand velocity" : "force") + " from " + path;
  std::vector<std::string> cells;
  while (csv.next(cells)) {
    const double t = csv.number(cells, static_cast<size_t>(tc));
    if (!in.t.empty() && !(t > in.t.back())) csv.fail("t_s must increase (" + fmtNum(t) + " after " + fmtNum(in.t.back()) + ")");
    if (in.t.empty() && t < 0) csv.fail("t_s must be >= 0");
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      if (vc[static_cast<size_t>(k)] >= 0) v[k] = csv.number(cells, static_cast<size_t>(vc[static_cast<size_t>(k)]));
    if (!velocity && !(v.norm() <= kAdmittanceMaxForce_N))
      csv.fail("|F| = " + fmtNum(v.norm()) + " N, more than the " + fmtNum(kAdmittanceMaxForce_N) + " N the analysis accepts");
    in.t.push_back(t);
    in.value.push_back(v);
  }
  if (in.t.size() < 2) throw InputError(path, "", "need at least two rows of samples");
  const double t0 = in.t.front();
  for (auto& t : in.t) t -= t0;  // the profile starts at its first row
  if (t0 != 0) in.description += " (shifted by " + fmtNum(-t0) + " s to start at 0)";
  return in;
}

namespace {
// smooth 0 -> 1 over [0, 1]
double smooth01(double s) { return s <= 0 ? 0 : s >= 1 ? 1 : 0.5 * (1 - std::cos(M_PI * s)); }

AdmittanceInput synthetic(const JsonView& v, double T) {
  AdmittanceInput in;
  const std::string type = v.choice("type", {"step", "ramp", "sine", "walking"});
  const double D = v.number("duration_s", type == "walking" ? 20.0 : 5.0, Check::Positive);
  // compared as a double: D / T can exceed every integer type (1e17 / 0.002 overflowed llround)
  const double periods = D / T;
  if (!(periods <= kAdmittanceMaxPeriods * (1 + 1e-9)))  // slack: 2000 s / 0.002 s rounds above 1e6
    v.failKey("duration_s", "duration_s / control_period_s = " + fmtNum(periods) + " control periods, more than the " + fmtNum(kAdmittanceMaxPeriods) +
                                " allowed (every method keeps its series)");
  const long n = static_cast<long>(std::llround(periods));
  if (type == "walking") {
    // the planned hand follows a sine-like path y = A sin(2 pi x / lambda) at a forward speed that rises
    // smoothly to V, holds and falls back to 0; the person's arm pulls the end effector toward it
    in.human = true;
    const double V = v.number("speed_m_s", 0.2, Check::Positive), A = v.number("amplitude_m", 0.3, Check::NonNegative);
    const double lambda = v.number("wavelength_m", 2.0, Check::Positive), ramp = v.number("ramp_s", 2.0, Check::Positive);
    in.human_stiffness = v.number("arm_stiffness_N_per_m", 100.0, Check::Positive);
    in.human_damping = v.number("arm_damping_Ns_per_m", 20.0, Check::NonNegative);
    if (2 * ramp > D) v.failKey("ramp_s", "twice the ramp must fit in duration_s");
    in.description = "walking: speed " + fmtNum(V) + " m/s along y = " + fmtNum(A) + " sin(2 pi x / " + fmtNum(lambda) + "), " + fmtNum(ramp) +
                     " s ramps, " + fmtNum(D) + " s; arm " + fmtNum(in.human_stiffness) + " N/m, " + fmtNum(in.human_damping) + " N s/m";
    auto speed = [&](double tt) { return V * std::min(smooth01(tt / ramp), smooth01((D - tt) / ramp)); };
    double x = 0;
    for (long k = 0; k <= n; ++k) {
      const double t = k * T;
      const double vx = speed(t);
      in.t.push_back(t);
      in.value.push_back(Eigen::Vector3d(vx, vx * A * 2 * M_PI / lambda * std::cos(2 * M_PI * x / lambda), 0));
      in.position.push_back(Eigen::Vector3d(x, A * std::sin(2 * M_PI * x / lambda), 0));
      // x by Simpson's rule over the step (speed() is smooth)
      x += T / 6 * (vx + 4 * speed(t + T / 2) + speed(t + T));
    }
    return in;
  }
  auto F = v.numbers("force_N", 3);
  if (!F) v.failKey("force_N", "required: [Fx, Fy, Fz] (N)");
  const Eigen::Vector3d F0((*F)[0], (*F)[1], (*F)[2]);
  if (!(F0.norm() <= kAdmittanceMaxForce_N))
    v.failKey("force_N", "|F| = " + fmtNum(F0.norm()) + " N, more than the " + fmtNum(kAdmittanceMaxForce_N) + " N the analysis accepts");
  const double t0 = v.number("start_s", 0.0, Check::NonNegative);
  if (!(t0 < D)) v.failKey("start_s", "must be smaller than duration_s");
  const double ramp = type == "ramp" ? v.number("ramp_s", 1.0, Check::Positive) : 0;
  const double period = type == "sine" ? v.number("period_s", 2.0, Check::Positive) : 0;
  in.description = type + " force [" + fmtNum(F0.x()) + ", " + fmtNum(F0.y()) + ", " + fmtNum(F0.z()) + "] N from " + fmtNum(t0) + " s, " + fmtNum(D) + " s";
  for (long k = 0; k <= n; ++k) {
    const double t = k * T;
    double s = 0;
    if (t >= t0) {
      if (type == "step") s = 1;
      else if (type == "ramp") s = std::min(1.0, (t - t0) / ramp);
      else s = std::sin(2 * M_PI * (t - t0) / period);
    }
    in.t.push_back(t);
    in.value.push_back(s * F0);
  }
  return in;
}
}  // namespace

AdmittanceOptions parseAdmittanceOptions(const Scenario& sc, const std::string& force_csv, const std::string& velocity_csv) {
  AdmittanceOptions o;
  Json empty = Json::object();
  auto it = sc.blocks.find("admittance");
  JsonView v(it == sc.blocks.end() ? empty : it->second, sc.file, "/admittance");
  v.requireObject();
  v.allow({"source", "notes"});
  AdmittanceParams& p = o.p;
  if (auto q = v.get("params")) {
    q->requireObject();
    p.beta = q->number("beta", p.beta, Check::Positive);
    p.epsilon = q->number("epsilon", p.epsilon, Check::Positive);
    if (!(p.epsilon < 1)) q->failKey("epsilon", "must be < 1 (eq. 6: 0 < epsilon < 1)");
    p.mu = q->number("mu", p.mu, Check::Positive);
    p.C0 = q->number("C0_Ns_per_m", p.C0, Check::Positive);
    p.fuzzy.C_min = q->number("C_min_Ns_per_m", p.fuzzy.C_min, Check::Positive);
    p.fuzzy.C_max = q->number("C_max_Ns_per_m", p.fuzzy.C_max, Check::Positive);
    if (!(p.fuzzy.C_max > p.fuzzy.C_min)) q->failKey("C_max_Ns_per_m", "must be > C_min_Ns_per_m");
    p.fuzzy.force_spacing_N = q->number("force_spacing_N", p.fuzzy.force_spacing_N, Check::Positive);
    p.fuzzy.velocity_spacing_m_s = q->number("velocity_spacing_m_s", p.fuzzy.velocity_spacing_m_s, Check::Positive);
    // eq. 6's mass lies between beta (1 - epsilon) C and beta C over the damping range
    const double M_lo = p.beta * (1 - p.epsilon) * std::min(p.C0, p.fuzzy.C_min), M_hi = p.beta * std::max(p.C0, p.fuzzy.C_max);
    if (!(M_lo > 0) || !std::isfinite(M_hi))
      q->failKey("beta", "the virtual mass beta C (eq. 6) spans [" + fmtNum(M_lo) + ", " + fmtNum(M_hi) + "] kg over the damping range: not a finite positive mass");
    q->finish();
  }
  if (auto z = v.get("z")) {
    z->requireObject();
    p.Mz = z->number("mass_kg", p.Mz, Check::Positive);
    p.Bz = z->number("damping_Ns_per_m", p.Bz, Check::Positive);
    p.Kz = z->number("stiffness_N_per_m", p.Kz, Check::NonNegative);
    z->finish();
  }
  if (auto f = v.get("feedforward")) {
    f->requireObject();
    p.observer_rate = f->number("observer_rate_per_s", p.observer_rate, Check::Positive);
    p.kf = f->number("gain", p.kf, Check::NonNegative);
    p.torque_threshold = f->number("torque_threshold_Nm", p.torque_threshold, Check::Positive);
    p.sa = f->number("sa", p.sa, Check::Positive);
    p.sb = f->number("sb", p.sb, Check::Any);
    f->finish();
  }
  p.T = v.numberIn("control_period_s", p.T, 1e-5, 0.1);
  if (auto m = v.get("methods")) {
    o.methods.clear();
    if (m->size() == 0) m->fail("give at least one of \"I\", \"II\", \"III\", \"IV\"");
    for (size_t i = 0; i < m->size(); ++i) {
      std::string s = (*m)[i].string();
      if (s == "I") o.methods.push_back(AdmittanceMethod::I);
      else if (s == "II") o.methods.push_back(AdmittanceMethod::II);
      else if (s == "III") o.methods.push_back(AdmittanceMethod::III);
      else if (s == "IV") o.methods.push_back(AdmittanceMethod::IV);
      else (*m)[i].fail("expected one of \"I\", \"II\", \"III\", \"IV\" (seed 003 sec. 5.2)");
      if (std::find(o.methods.begin(), o.methods.end() - 1, o.methods.back()) != o.methods.end() - 1)
        (*m)[i].fail("method \"" + s + "\" is listed twice");
    }
  }
  // a CSV's rows are capped while it is read; its span in control periods is known only with T
  auto readCsv = [&](const std::string& path, bool vel) {
    AdmittanceInput in = readAdmittanceCsv(path, vel);
    const double periods = in.duration() / p.T;
    if (!(periods <= kAdmittanceMaxPeriods * (1 + 1e-9)))  // slack: 2000 s / 0.002 s rounds above 1e6
      throw InputError(path, "", "t_s spans " + fmtNum(in.duration()) + " s = " + fmtNum(periods) + " control periods of " + fmtNum(p.T) +
                                     " s, more than the " + fmtNum(kAdmittanceMaxPeriods) + " allowed (every method keeps its series)");
    return in;
  };
  if (!force_csv.empty() || !velocity_csv.empty()) {
    if (!force_csv.empty() && !velocity_csv.empty()) throw InputError("--force-csv/--velocity-csv", "", "give one of the two");
    v.allow({"input"});
    o.input = readCsv(force_csv.empty() ? velocity_csv : force_csv, force_csv.empty());
  } else if (auto in = v.get("input")) {
    in->requireObject();
    if (in->has("force_csv") || in->has("velocity_csv")) {
      const bool vel = in->has("velocity_csv");
      std::string path = in->string(vel ? "velocity_csv" : "force_csv");
      if (!path.empty() && path[0] != '/') {
        auto slash = sc.file.find_last_of('/');
        if (slash != std::string::npos) path = sc.file.substr(0, slash + 1) + path;
      }
      o.input = readCsv(path, vel);
    } else {
      o.input = synthetic(*in, p.T);
      for (size_t k = 0; k < o.input.t.size(); ++k)
        if (!o.input.value[k].allFinite() || (o.input.human && !o.input.position[k].allFinite()))
          in->fail("the input's values overflow at t = " + fmtNum(o.input.t[k]) + " s (not finite): lower its magnitudes");
    }
    in->finish();
  } else {
    v.failKey("input", "required: {\"type\": \"step\"|\"ramp\"|\"sine\"|\"walking\", ...}, {\"force_csv\": FILE} or {\"velocity_csv\": FILE} (or --force-csv/--velocity-csv)");
  }
  v.finish();
  return o;
}

FeedForwardModel feedForwardModel(const RobotModel& robot, const RobotState& state) {
  FeedForwardModel f;
  if (!robot.tool) throw AnalysisError("method IV's feed-forward needs the robot's tool (the hand holds it)");
  Eigen::MatrixXd J, M;
  std::optional<Multibody> mb;
  try {
    mb.emplace(robot);
    mb->setState(state);
    J = mb->stationJacobian(robot.tool->link, robot.tool->offset.p);
    M = mb->massMatrix();
  } catch (const AnalysisError&) {
    throw;
  } catch (const std::exception& e) {
    throw AnalysisError("method IV's feed-forward: the Jacobian and mass matrix of robot '" + robot.name + "' at the scenario's q could not be computed: " +
                        libraryReason(e.what()));
  }
  const auto n = static_cast<Eigen::Index>(robot.dof());
  f.Jv.resize(3, n);
  f.M.resize(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    f.Jv.col(a) = J.col(mb->jointU(static_cast<int>(a)));
    for (Eigen::Index b = 0; b < n; ++b) f.M(a, b) = M(mb->jointU(static_cast<int>(a)), mb->jointU(static_cast<int>(b)));
  }
  f.MinvJvT = f.M.ldlt().solve(f.Jv.transpose());
  if (!f.MinvJvT.allFinite()) throw AnalysisError("method IV's feed-forward: the arm's mass matrix at the scenario's q is singular");
  return f;
}

namespace {
// eq. 22 as read here: joint j (j < 3) gets gain kf when |tau_j| >= tau_dl or |dtau_j| >= dtau_du, the
// sine ramp 0.5 (sin(sa |dtau_j| + sb) + 1) between dtau_dl and dtau_du, 0 below; the thresholds are the
// ends of the sine's rise, dtau_dl = (3 pi / 2 - sb) / sa and dtau_du = (5 pi / 2 - sb) / sa.
// The gate is decided from the observer's state at the start of the control period (its estimate and
// rate then), the feed-forward applied with the updated estimate: a causal controller, and a gate that
// does not jump with the force being solved for in the inverse problem.
Eigen::VectorXd feedForwardGate(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat, const Eigen::Vector3d& Fhat_dot) {
  const Eigen::VectorXd tau = ff.Jv.transpose() * Fhat, dtau = ff.Jv.transpose() * Fhat_dot;
  const double dl = (1.5 * M_PI - p.sb) / p.sa, du = (2.5 * M_PI - p.sb) / p.sa;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(tau.size());
  for (Eigen::Index j = 0; j < std::min<Eigen::Index>(3, tau.size()); ++j) {
    const double a = std::abs(tau[j]), r = std::abs(dtau[j]);
    if (a >= p.torque_threshold || r >= du) g[j] = 1;
    else if (r > dl) g[j] = 0.5 * (std::sin(p.sa * r + p.sb) + 1);
  }
  return g;
}
Eigen::Vector3d feedForward(const FeedForwardModel& ff, const AdmittanceParams& p, const Eigen::Vector3d& Fhat, const Eigen::VectorXd& gate) {
  const Eigen::VectorXd qf = p.T * p.kf * gate.asDiagonal() * (ff.MinvJvT * Fhat);  // eq. 21: T K_f M^-1 tau
  return ff.Jv * qf;                                                              // eq. 23
}

struct AxisState {
  double vd = 0;  // admittance velocity (x, y)
};
}  // namespace

AdmittanceMethodResult runAdmittance(const AdmittanceInput& in, AdmittanceMethod m, const AdmittanceParams& p, const FeedForwardModel* ff) {
  AdmittanceMethodResult res;
  res.method = m;
  if (m == AdmittanceMethod::IV && !ff) throw AnalysisError("method IV needs the robot model for its feed-forward");
  if (m == AdmittanceMethod::IV && in.inverse)
    throw AnalysisError("method IV with a hand-velocity input: the exact inverse is unstable (the feed-forward passes the force to the velocity "
                        "within one control period, so the force that tracks the velocity exactly oscillates and grows); use a walking input "
                        "(a person model) or a force profile for method IV, or --method I,II,III");
  const double T = p.T;
  const std::string who = std::string("admittance method ") + toString(m);
  if (!(T > 0) || !std::isfinite(T)) throw AnalysisError(who + ": the control period must be a finite number > 0 (got " + fmtNum(T) + " s)");
  if (in.t.empty() || in.value.size() != in.t.size() || (in.human && in.position.size() != in.t.size()))
    throw AnalysisError(who + ": the input has no samples (or its columns differ in length)");
  // the limit of parseAdmittanceOptions, kept here for callers of the library (compared as a double:
  // the count can exceed every integer type)
  const double periods = in.duration() / T;
  if (!(periods <= kAdmittanceMaxPeriods * (1 + 1e-9)))  // slack: 2000 s / 0.002 s rounds above 1e6
    throw AnalysisError(who + ": the input spans " + fmtNum(periods) + " control periods, more than the " + fmtNum(kAdmittanceMaxPeriods) + " allowed");
  const long n = static_cast<long>(std::floor(periods + 1e-9));
  // z: M z'' + B z' + K (z - z_d) = F_z, exact zero-order-hold discretization
  Eigen::Matrix2d Az;
  Az << 0, 1, -p.Kz / p.Mz, -p.Bz / p.Mz;
  Eigen::Matrix4d big = Eigen::Matrix4d::Zero();
  big.topLeftCorner(2, 2) = Az * T;
  big(1, 2) = T / p.Mz;
  // exp of [[A T, b T], [0, 0]] gives Phi and Gamma; by scaling and squaring with a Taylor series
  // (the scaling brings the norm below 1/2: 20 terms are then exact to rounding)
  Eigen::Matrix4d E = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  {
    const double nb = big.cwiseAbs().rowwise().sum().maxCoeff();
    if (!std::isfinite(nb) || nb > 1e6)
      throw AnalysisError(who + ": the z support is too stiff for the control period (|A T| = " + fmtNum(nb) + " with K_z / M_z = " + fmtNum(p.Kz / p.Mz) +
                          " 1/s^2, B_z / M_z = " + fmtNum(p.Bz / p.Mz) + " 1/s, T = " + fmtNum(T) + " s): raise z.mass_kg or lower its stiffness/damping");
    int squarings = 10;
    while (squarings < 40 && nb / std::ldexp(1.0, squarings) > 0.5) ++squarings;
    Eigen::Matrix4d X = big / std::ldexp(1.0, squarings);
    for (int k = 1; k < 20; ++k) {
      term = term * X / k;
      E += term;
    }
    for (int s = 0; s < squarings; ++s) E = E * E;
  }
  const Eigen::Matrix2d Phi = E.topLeftCorner(2, 2);
  const Eigen::Vector2d Gam = E.block(0, 2, 2, 1);
  if (!Phi.allFinite() || !Gam.allFinite()) throw AnalysisError(who + ": the z support's discretization is not finite (check the z block)");
  const double aobs = 1 - std::exp(-p.observer_rate * T);
  const bool fuzzy = m != AdmittanceMethod::I, varmass = m == AdmittanceMethod::III || m == AdmittanceMethod::IV;
  auto CM = [&](double v, double F, double& C, double& M) {
    C = fuzzy ? p.fuzzy(v, F) : p.C0;
    M = varmass ? virtualMass(C, p) : p.beta * p.C0;
  };
  auto vadm = [&](double vd, double F, double C, double M) {
    const double vinf = F / C;
    return vinf + (vd - vinf) * std::exp(-C * T / M);
  };
  Eigen::Vector2d vd = Eigen::Vector2d::Zero();
  Eigen::Vector2d ez = Eigen::Vector2d::Zero();  // z - z_d, z'
  Eigen::Vector3d Fhat = Eigen::Vector3d::Zero(), dvf = Eigen::Vector3d::Zero();
  Eigen::Vector3d vr = Eigen::Vector3d::Zero(), xr = Eigen::Vector3d::Zero();
  if (in.inverse) {
    vr = in.at(0);
    vd = vr.head<2>();
    ez[1] = vr.z();
  }
  double sumF = 0, sumV = 0;
  res.C_min = res.M_min = 1e300;
  res.C_max = res.M_max = -1e300;
  auto& S = res.series;
  const size_t reserve = static_cast<size_t>(n) + 1;
  S.t.reserve(reserve);
  S.F.reserve(reserve);
  S.v.reserve(reserve);
  S.dvf.reserve(reserve);
  S.C.reserve(reserve);
  S.M.reserve(reserve);
  Eigen::Vector3d Fhat_dot = Eigen::Vector3d::Zero();
  Eigen::VectorXd gate;
  for (long k = 0; k <= n; ++k) {
    const double t = k * T;
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    Eigen::Vector2d C, M;
    if (m == AdmittanceMethod::IV) gate = feedForwardGate(*ff, p, Fhat, Fhat_dot);
    if (in.human) {
      const size_t kk = std::min(static_cast<size_t>(k), in.t.size() - 1);
      F = in.human_stiffness * (in.position[kk] - xr) + in.human_damping * (in.value[kk] - vr);
    } else if (!in.inverse || k == n) {
      F = in.inverse ? (S.F.empty() ? Eigen::Vector3d::Zero() : S.F.back()) : in.at(t);
    } else {
      // the force that makes the robot's velocity at t + T equal the hand's (Gauss-Seidel over the
      // axes, bisection per axis: the feed-forward couples them through J M^-1 J^T)
      const Eigen::Vector3d target = in.at(t + T);
      F = S.F.empty() ? Eigen::Vector3d::Zero() : S.F.back();
      auto next = [&](const Eigen::Vector3d& Fv, int axis) {
        Eigen::Vector3d fh = Fhat + aobs * (Fv - Fhat);
        double ff_i = 0;
        if (m == AdmittanceMethod::IV) ff_i = feedForward(*ff, p, fh, gate)[axis];
        if (axis < 2) {
          double c, mm;
          CM(vr[axis], Fv[axis], c, mm);
          return vadm(vd[axis], Fv[axis], c, mm) + ff_i;
        }
        return (Phi * ez + Gam * Fv.z())[1] + ff_i;
      };
      for (int sweep = 0; sweep < (m == AdmittanceMethod::IV ? 30 : 1); ++sweep) {
        Eigen::Vector3d before = F;
        for (int axis = 0; axis < 3; ++axis) {
          auto g = [&](double f) {
            Eigen::Vector3d Fv = F;
            Fv[axis] = f;
            return next(Fv, axis) - target[axis];
          };
          double lo = F[axis] - 1, hi = F[axis] + 1;
          double glo = g(lo), ghi = g(hi);
          for (int e = 0; e < 60 && glo * ghi > 0; ++e) {
            const double w = hi - lo;
            if (glo > 0) { lo -= w; glo = g(lo); }
            else { hi += w; ghi = g(hi); }
          }
          if (glo * ghi > 0) throw AnalysisError("admittance: no force reproduces the hand velocity at t = " + fmtNum(t) + " s");
          for (int it = 0; it < 200 && hi - lo > 1e-11 * std::max(1.0, std::abs(lo)); ++it) {
            const double mid = 0.5 * (lo + hi), gm = g(mid);
            if ((gm > 0) == (ghi > 0)) { hi = mid; ghi = gm; }
            else { lo = mid; glo = gm; }
          }
          F[axis] = 0.5 * (lo + hi);
        }
        if ((F - before).norm() < 1e-9) break;
      }
      double resid = 0;
      for (int axis = 0; axis < 3; ++axis) resid = std::max(resid, std::abs(next(F, axis) - target[axis]));
      res.max_inverse_residual_m_s = std::max(res.max_inverse_residual_m_s, resid);
    }
    if (!F.allFinite() || !(F.norm() <= kAdmittanceMaxForce_N)) {
      const std::string what = in.human ? "the person's force" : in.inverse ? "the force that reproduces the hand velocity" : "the input force";
      throw AnalysisError(who + ": " + what + " reaches |F| = " + fmtNum(F.norm()) + " N at t = " + fmtNum(t) + " s, more than the " +
                          fmtNum(kAdmittanceMaxForce_N) + " N the analysis accepts: " +
                          (in.human ? "the walk asks too much of the arm (speed, amplitude, wavelength), or the loop is unstable at this control period "
                                      "(lower the arm stiffness/damping of the walk, the feed-forward gain, or raise the damping C)"
                           : in.inverse ? "the hand velocity asks too much, or the loop is unstable at this control period"
                                        : "lower the input force"));
    }
    for (int a = 0; a < 2; ++a) CM(vr[a], F[a], C[a], M[a]);
    // a non-finite state would vanish from the maxima below (std::max drops NaN) and leave a silently
    // wrong summary
    if (!C.allFinite() || !M.allFinite() || !(C.minCoeff() > 0) || !(M.minCoeff() > 0))
      throw AnalysisError(who + ": the damping or virtual mass is not a finite positive number at t = " + fmtNum(t) + " s (C = [" + fmtNum(C[0]) + ", " +
                          fmtNum(C[1]) + "] N s/m, M = [" + fmtNum(M[0]) + ", " + fmtNum(M[1]) + "] kg): check the params block");
    if (!vr.allFinite() || !xr.allFinite() || !ez.allFinite() || !dvf.allFinite())
      throw AnalysisError(who + ": the controller's velocity is not finite at t = " + fmtNum(t) + " s (the loop diverges)");
    S.t.push_back(t);
    S.F.push_back(F);
    S.v.push_back(vr);
    S.dvf.push_back(dvf);
    S.C.push_back(C);
    S.M.push_back(M);
    const double fh = F.head<2>().norm(), vh = vr.head<2>().norm();
    res.max_force_N = std::max(res.max_force_N, fh);
    res.max_speed_m_s = std::max(res.max_speed_m_s, vh);
    sumF += fh;
    sumV += vh;
    res.C_min = std::min(res.C_min, C.minCoeff());
    res.C_max = std::max(res.C_max, C.maxCoeff());
    res.M_min = std::min(res.M_min, M.minCoeff());
    res.M_max = std::max(res.M_max, M.maxCoeff());
    res.max_z_force_N = std::max(res.max_z_force_N, std::abs(F.z()));
    res.max_z_speed_m_s = std::max(res.max_z_speed_m_s, std::abs(vr.z()));
    res.max_z_deflection_m = std::max(res.max_z_deflection_m, std::abs(ez[0]));
    res.max_feedforward_m_s = std::max(res.max_feedforward_m_s, dvf.norm());
    if (k == n) break;
    // the step to t + T
    for (int a = 0; a < 2; ++a) vd[a] = vadm(vd[a], F[a], C[a], M[a]);
    ez = Phi * ez + Gam * F.z();
    Fhat_dot = p.observer_rate * (F - Fhat);  // eq. 14 with an ideal model: tau_d = J^T F_h
    Fhat += aobs * (F - Fhat);
    dvf = m == AdmittanceMethod::IV ? feedForward(*ff, p, Fhat, gate) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d vnew = Eigen::Vector3d(vd[0], vd[1], ez[1]) + dvf;
    xr += 0.5 * T * (vr + vnew);
    vr = vnew;
  }
  if (res.max_inverse_residual_m_s > 1e-6)
    res.warnings.push_back(std::string("method ") + toString(m) + ": the inverse solve misses the hand velocity by up to " + fmtNum(res.max_inverse_residual_m_s) +
                           " m/s (the feed-forward's gate switches)");
  const double N = static_cast<double>(S.t.size());
  res.mean_force_N = sumF / N;
  res.mean_speed_m_s = sumV / N;
  S.z_final = ez[0];
  return res;
}

AdmittanceResult analyseAdmittance(const Scenario& sc, const AdmittanceOptions& o) {
  AdmittanceResult r;
  r.robot = sc.robot.name;
  r.scenario = sc.name;
  r.input = o.input;
  r.params = o.p;
  std::optional<FeedForwardModel> ff;
  if (std::find(o.methods.begin(), o.methods.end(), AdmittanceMethod::IV) != o.methods.end()) ff = feedForwardModel(sc.robot, sc.state);
  for (auto m : o.methods) r.methods.push_back(runAdmittance(o.input, m, o.p, ff ? &*ff : nullptr));
  return r;
}

OJson admittanceToJson(const AdmittanceResult& r) {
  OJson j;
  j["robot"] = r.robot;
  j["analysis"] = "admittance";
  j["input"] = r.input.description;
  j["mode"] = r.input.inverse ? "inverse (the force for the hand's velocity)" : "forward (the velocity for the force)";
  j["duration_s"] = r.input.duration();
  j["control_period_s"] = r.params.T;
  OJson p;
  p["beta_s"] = r.params.beta;
  p["epsilon"] = r.params.epsilon;
  p["mu_m_per_Ns"] = r.params.mu;
  p["C0_Ns_per_m"] = r.params.C0;
  p["C_range_Ns_per_m"] = OJson::array({r.params.fuzzy.C_min, r.params.fuzzy.C_max});
  p["z_mass_kg"] = r.params.Mz;
  p["z_damping_Ns_per_m"] = r.params.Bz;
  p["z_stiffness_N_per_m"] = r.params.Kz;
  j["params"] = p;
  OJson ms = OJson::array();
  for (const auto& m : r.methods) {
    OJson x;
    x["method"] = toString(m.method);
    x["description"] = describe(m.method);
    x["max_force_N"] = m.max_force_N;
    x["mean_force_N"] = m.mean_force_N;
    x["max_speed_m_s"] = m.max_speed_m_s;
    x["mean_speed_m_s"] = m.mean_speed_m_s;
    x["damping_range_Ns_per_m"] = OJson::array({m.C_min, m.C_max});
    x["mass_range_kg"] = OJson::array({m.M_min, m.M_max});
    x["max_feedforward_m_s"] = m.max_feedforward_m_s;
    x["max_z_force_N"] = m.max_z_force_N;
    x["max_z_speed_m_s"] = m.max_z_speed_m_s;
    x["max_z_deflection_m"] = m.max_z_deflection_m;
    if (r.input.inverse) x["max_inverse_residual_m_s"] = m.max_inverse_residual_m_s;
    x["warnings"] = m.warnings;
    ms.push_back(x);
  }
  j["methods"] = ms;
  return j;
}

Table admittanceToTable(const AdmittanceResult& r) {
  Table t;
  t.header = {"method", "max_force_N", "mean_force_N", "max_speed_m_s", "mean_speed_m_s", "C_min_Ns_per_m", "C_max_Ns_per_m", "M_min_kg", "M_max_kg"};
  for (const auto& m : r.methods)
    t.rows.push_back({toString(m.method), m.max_force_N, m.mean_force_N, m.max_speed_m_s, m.mean_speed_m_s, m.C_min, m.C_max, m.M_min, m.M_max});
  return t;
}

namespace {
// the series CSV in pieces of at most 4096 rows (a table of every row would take about 1 kB a row)
void seriesCsvPieces(const AdmittanceResult& r, const std::function<void(const std::string&)>& put) {
  Table t;
  t.header = {"method", "t_s", "Fx_N", "Fy_N", "Fz_N", "vx_m_s", "vy_m_s", "vz_m_s", "Cx_Ns_per_m", "Cy_Ns_per_m", "Mx_kg", "My_kg",
              "dvf_x_m_s", "dvf_y_m_s", "dvf_z_m_s"};
  bool header = true;
  auto flush = [&] {
    put(toCsvText(t, header));
    header = false;
    t.rows.clear();
  };
  for (const auto& m : r.methods) {
    const auto& s = m.series;
    for (size_t k = 0; k < s.t.size(); ++k) {
      t.rows.push_back({toString(m.method), s.t[k], s.F[k].x(), s.F[k].y(), s.F[k].z(), s.v[k].x(), s.v[k].y(), s.v[k].z(), s.C[k].x(), s.C[k].y(),
                        s.M[k].x(), s.M[k].y(), s.dvf[k].x(), s.dvf[k].y(), s.dvf[k].z()});
      if (t.rows.size() == 4096) flush();
    }
  }
  if (header || !t.rows.empty()) flush();
}
}  // namespace

std::string admittanceSeriesCsv(const AdmittanceResult& r) {
  std::string out;
  seriesCsvPieces(r, [&](const std::string& piece) { out += piece; });
  return out;
}

void writeAdmittanceSeriesCsv(const AdmittanceResult& r, const std::string& path) {
  TextSink sink(path);
  seriesCsvPieces(r, [&](const std::string& piece) { sink.write(piece); });
  sink.close();
}

}  // namespace hstool
