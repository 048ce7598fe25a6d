// hs-tool admittance: seed 003's variable admittance controller (Methods I-IV) on a force or hand-velocity profile.
#include <algorithm>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hstool/analyses/admittance.hpp"
#include "hstool/core/error.hpp"

namespace hstool::cli {

Command registerAdmittance(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string force_csv, velocity_csv, methods, series;
    bool check = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "admittance", "seed 003's variable admittance (fuzzy damping, eq. 6 mass, feed-forward): velocity for a force, or force for a walk");
  sub->footer(
      "Examples:\n"
      "  hs-tool admittance --config configs/scenarios/ur3e-scout-admittance.json | jq '.methods[] | [.method, .max_force_N]'\n"
      "  hs-tool admittance --config configs/scenarios/ur3e-scout-admittance.json --force-csv push.csv --method I,IV --series v.csv\n"
      "Force CSV: t_s,Fx_N,Fy_N,Fz_N (forward: the controller's velocity); velocity CSV: t_s,vx_m_s,vy_m_s,vz_m_s\n"
      "(inverse: the force the person must apply). Methods: I constant admittance, II fuzzy damping, III + eq. 6 mass,\n"
      "IV + observer feed-forward (needs the robot: its Jacobian and mass matrix at the scenario's q).");
  addConfigOptions(sub, o->c);
  sub->add_option("--force-csv", o->force_csv, "force profile CSV (t_s, Fx_N, Fy_N, Fz_N): replaces the scenario's input");
  sub->add_option("--velocity-csv", o->velocity_csv, "hand velocity CSV (t_s, vx_m_s, vy_m_s, vz_m_s): the inverse problem");
  sub->add_option("--method", o->methods, "methods to run, comma-separated: I,II,III,IV (default all, or the scenario's)");
  sub->add_flag("--check", o->check, "exit 4 when the platform exceeds the base's speed or yaw-rate limit (velocity_split)");
  sub->add_option("--series", o->series,
                  "write the time series of every method (force, velocity, damping, mass, feed-forward) as CSV to FILE");
  return {sub, [o]() {
            Scenario sc = loadChecked(o->c);
            AdmittanceOptions opts = parseAdmittanceOptions(sc, o->force_csv, o->velocity_csv);
            if (!o->methods.empty()) {
              opts.methods.clear();
              std::stringstream ss(o->methods);
              std::string m;
              while (std::getline(ss, m, ',')) {
                if (m == "I")
                  opts.methods.push_back(AdmittanceMethod::I);
                else if (m == "II")
                  opts.methods.push_back(AdmittanceMethod::II);
                else if (m == "III")
                  opts.methods.push_back(AdmittanceMethod::III);
                else if (m == "IV")
                  opts.methods.push_back(AdmittanceMethod::IV);
                else
                  throw InputError("--method", "", "unknown method '" + m + "'; expected I, II, III or IV");
                if (std::count(opts.methods.begin(), opts.methods.end(), opts.methods.back()) > 1)
                  throw InputError("--method", "", "method '" + m + "' is listed twice");
              }
            }
            AdmittanceResult r = analyseAdmittance(sc.robot, sc.state, opts);
            r.scenario = sc.name;
            for (const auto& m : r.methods)
              for (const auto& w : m.warnings) std::cerr << "hs-tool: warning: " << w << "\n";
            writeText(o->c.format == "csv" ? toCsvText(toTable(r)) : toJsonText(toJson(r)), o->c.output);
            if (!o->series.empty()) writeSeriesCsv(r, o->series);
            for (const auto& m : r.methods)
              if (o->check && m.platform && m.platform->limit_exceeded) return static_cast<int>(kExitLimitExceeded);
            return 0;
          }};
}

}  // namespace hstool::cli
