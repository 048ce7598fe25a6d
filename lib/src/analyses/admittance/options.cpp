// admittance options (docs/formats.md "admittance"): read and validate the scenario's "admittance" block,
// the input CSVs (forces or hand velocities) and the synthetic inputs (step, ramp, sine, walking).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "analyses/admittance/admittance_impl.hpp"
#include "hstool/analyses/admittance.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/json_reader.hpp"

namespace hstool {

AdmittanceInput readAdmittanceCsv(const std::string& path, bool velocity) {
  const std::vector<std::string> want =
      velocity ? std::vector<std::string>{"vx_m_s", "vy_m_s", "vz_m_s"} : std::vector<std::string>{"Fx_N", "Fy_N", "Fz_N"};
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
    v.failKey("duration_s", "duration_s / control_period_s = " + fmtNum(periods) + " control periods, more than the " +
                                fmtNum(kAdmittanceMaxPeriods) + " allowed (every method keeps its series)");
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
    in.vertical_load_N = v.numberIn("vertical_load_N", 0.0, 0.0, kAdmittanceMaxForce_N);  // seed 003 sec. 5.4: about 30 N
    in.vertical_load_start_s = v.numberIn("vertical_load_start_s", 0.0, 0.0, D);
    in.description = "walking: speed " + fmtNum(V) + " m/s along y = " + fmtNum(A) + " sin(2 pi x / " + fmtNum(lambda) + "), " +
                     fmtNum(ramp) + " s ramps, " + fmtNum(D) + " s; arm " + fmtNum(in.human_stiffness) + " N/m, " +
                     fmtNum(in.human_damping) + " N s/m";
    if (in.vertical_load_N > 0)
      in.description += "; leaning " + fmtNum(in.vertical_load_N) + " N down from " + fmtNum(in.vertical_load_start_s) + " s";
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
  in.description = type + " force [" + fmtNum(F0.x()) + ", " + fmtNum(F0.y()) + ", " + fmtNum(F0.z()) + "] N from " + fmtNum(t0) + " s, " +
                   fmtNum(D) + " s";
  for (long k = 0; k <= n; ++k) {
    const double t = k * T;
    double s = 0;
    if (t >= t0) {
      if (type == "step")
        s = 1;
      else if (type == "ramp")
        s = std::min(1.0, (t - t0) / ramp);
      else
        s = std::sin(2 * M_PI * (t - t0) / period);
    }
    in.t.push_back(t);
    in.value.push_back(s * F0);
  }
  return in;
}

// the controller's parameters (eq. 6, eq. 8's fuzzy sets; Table 2)
void readParams(const JsonView& v, AdmittanceParams& p) {
  auto q = v.get("params");
  if (!q) return;
  q->requireObject();
  p.beta_s = q->number("beta", p.beta_s, Check::Positive);
  p.epsilon = q->number("epsilon", p.epsilon, Check::Positive);
  if (!(p.epsilon < 1)) q->failKey("epsilon", "must be < 1 (eq. 6: 0 < epsilon < 1)");
  p.mu_m_per_Ns = q->number("mu", p.mu_m_per_Ns, Check::Positive);
  p.C0_Ns_per_m = q->number("C0_Ns_per_m", p.C0_Ns_per_m, Check::Positive);
  p.fuzzy.C_min_Ns_per_m = q->number("C_min_Ns_per_m", p.fuzzy.C_min_Ns_per_m, Check::Positive);
  p.fuzzy.C_max_Ns_per_m = q->number("C_max_Ns_per_m", p.fuzzy.C_max_Ns_per_m, Check::Positive);
  if (!(p.fuzzy.C_max_Ns_per_m > p.fuzzy.C_min_Ns_per_m)) q->failKey("C_max_Ns_per_m", "must be > C_min_Ns_per_m");
  p.fuzzy.force_spacing_N = q->number("force_spacing_N", p.fuzzy.force_spacing_N, Check::Positive);
  p.fuzzy.velocity_spacing_m_s = q->number("velocity_spacing_m_s", p.fuzzy.velocity_spacing_m_s, Check::Positive);
  // eq. 6's mass lies between beta (1 - epsilon) C and beta C over the damping range
  const double M_lo = p.beta_s * (1 - p.epsilon) * std::min(p.C0_Ns_per_m, p.fuzzy.C_min_Ns_per_m),
               M_hi = p.beta_s * std::max(p.C0_Ns_per_m, p.fuzzy.C_max_Ns_per_m);
  if (!(M_lo > 0) || !std::isfinite(M_hi))
    q->failKey("beta", "the virtual mass beta C (eq. 6) spans [" + fmtNum(M_lo) + ", " + fmtNum(M_hi) +
                           "] kg over the damping range: not a finite positive mass");
  q->finish();
}

// the z support (eq. 24) and the observer and feed-forward (eq. 14, 21-22)
void readSupportAndFeedForward(const JsonView& v, AdmittanceParams& p) {
  if (auto z = v.get("z")) {
    z->requireObject();
    p.Mz_kg = z->number("mass_kg", p.Mz_kg, Check::Positive);
    p.Bz_Ns_per_m = z->number("damping_Ns_per_m", p.Bz_Ns_per_m, Check::Positive);
    p.Kz_N_per_m = z->number("stiffness_N_per_m", p.Kz_N_per_m, Check::NonNegative);
    z->finish();
  }
  if (auto f = v.get("feedforward")) {
    f->requireObject();
    p.observer_rate_per_s = f->number("observer_rate_per_s", p.observer_rate_per_s, Check::Positive);
    p.kf = f->number("gain", p.kf, Check::NonNegative);
    p.torque_threshold_Nm = f->number("torque_threshold_Nm", p.torque_threshold_Nm, Check::Positive);
    p.sa = f->number("sa", p.sa, Check::Positive);
    p.sb = f->number("sb", p.sb, Check::Any);
    f->finish();
  }
}

// the methods to run (sec. 5.2), each once
void readMethods(const JsonView& v, std::vector<AdmittanceMethod>& methods) {
  auto m = v.get("methods");
  if (!m) return;
  methods.clear();
  if (m->size() == 0) m->fail("give at least one of \"I\", \"II\", \"III\", \"IV\"");
  for (size_t i = 0; i < m->size(); ++i) {
    std::string s = (*m)[i].string();
    if (s == "I")
      methods.push_back(AdmittanceMethod::I);
    else if (s == "II")
      methods.push_back(AdmittanceMethod::II);
    else if (s == "III")
      methods.push_back(AdmittanceMethod::III);
    else if (s == "IV")
      methods.push_back(AdmittanceMethod::IV);
    else
      (*m)[i].fail("expected one of \"I\", \"II\", \"III\", \"IV\" (seed 003 sec. 5.2)");
    if (std::find(methods.begin(), methods.end() - 1, methods.back()) != methods.end() - 1)
      (*m)[i].fail("method \"" + s + "\" is listed twice");
  }
}

// a CSV's rows are capped while it is read; its span in control periods is known only with T
AdmittanceInput readCsvInput(const std::string& path, bool vel, double T) {
  AdmittanceInput in = readAdmittanceCsv(path, vel);
  const double periods = in.duration() / T;
  if (!(periods <= kAdmittanceMaxPeriods * (1 + 1e-9)))  // slack: 2000 s / 0.002 s rounds above 1e6
    throw InputError(path, "",
                     "t_s spans " + fmtNum(in.duration()) + " s = " + fmtNum(periods) + " control periods of " + fmtNum(T) +
                         " s, more than the " + fmtNum(kAdmittanceMaxPeriods) + " allowed (every method keeps its series)");
  return in;
}

// the input: a CSV from the command line, a CSV named in the block (relative to the scenario) or a
// synthetic profile
AdmittanceInput readInput(const JsonView& v, const Scenario& sc, const std::string& force_csv, const std::string& velocity_csv, double T) {
  if (!force_csv.empty() || !velocity_csv.empty()) {
    if (!force_csv.empty() && !velocity_csv.empty()) throw InputError("--force-csv/--velocity-csv", "", "give one of the two");
    v.allow({"input"});
    return readCsvInput(force_csv.empty() ? velocity_csv : force_csv, force_csv.empty(), T);
  }
  auto in = v.get("input");
  if (!in)
    v.failKey("input",
              "required: {\"type\": \"step\"|\"ramp\"|\"sine\"|\"walking\", ...}, {\"force_csv\": FILE} or {\"velocity_csv\": FILE} (or "
              "--force-csv/--velocity-csv)");
  in->requireObject();
  AdmittanceInput out;
  if (in->has("force_csv") || in->has("velocity_csv")) {
    const bool vel = in->has("velocity_csv");
    std::string path = in->string(vel ? "velocity_csv" : "force_csv");
    if (!path.empty() && path[0] != '/') {
      auto slash = sc.file.find_last_of('/');
      if (slash != std::string::npos) path = sc.file.substr(0, slash + 1) + path;
    }
    out = readCsvInput(path, vel, T);
  } else {
    out = synthetic(*in, T);
    for (size_t k = 0; k < out.t.size(); ++k)
      if (!out.value[k].allFinite() || (out.human && !out.position[k].allFinite()))
        in->fail("the input's values overflow at t = " + fmtNum(out.t[k]) + " s (not finite): lower its magnitudes");
  }
  in->finish();
  return out;
}
}  // namespace

namespace {
/// The split's geometry at parse time: the robot needs a tool (the hand holds it) and the tool must sit at
/// least kSplitMinAxleOffset_m ahead of or behind the axle line: omega = v_lateral / d_x (eq. 47-48's
/// inverse) grows without bound as d_x -> 0 (d_x = -5.5e-6 m gave 6.9e8 rad/s).
void checkSplitGeometry(const Scenario& sc, const JsonView& v) {
  if (!sc.robot.tool)
    v.failKey("velocity_split",
              "the split of seed 003 eq. 47-48 needs the robot's tool (the hand holds it): " + sc.robot.file + " has no /tool");
  const double dx = admittance::platformSplitGeometry(sc.robot, sc.state).tool_offset_m.x();
  if (!(std::abs(dx) >= kSplitMinAxleOffset_m))
    v.failKey("velocity_split", "the tool is " + fmtNum(dx) + " m ahead of the platform's axle line, less than " +
                                    fmtNum(kSplitMinAxleOffset_m) + " m: the nonholonomic platform's yaw rate omega = v_lateral / d_x" +
                                    " would be unbounded (move the tool: the robot file " + sc.robot.file +
                                    " /tool, the base mount, or the scenario's /q)");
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
  readParams(v, p);
  readSupportAndFeedForward(v, p);
  p.T_s = v.numberIn("control_period_s", p.T_s, 1e-5, 0.1);
  readMethods(v, o.methods);
  o.velocity_split = v.boolean("velocity_split", false);  // seed 003 eq. 47-48
  if (o.velocity_split && sc.robot.base.type != BaseType::DiffDrive)
    v.failKey("velocity_split", "the split of seed 003 eq. 47-48 needs a diff-drive base (robot '" + sc.robot.name + "' has none)");
  if (o.velocity_split) checkSplitGeometry(sc, v);
  o.input = readInput(v, sc, force_csv, velocity_csv, p.T_s);
  v.finish();
  return o;
}

}  // namespace hstool
