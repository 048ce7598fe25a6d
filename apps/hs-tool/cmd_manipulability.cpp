// hs-tool manipulability: posture quality indices at a configuration (seeds 002, 003).
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hstool/analyses/manipulability.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/core/error.hpp"
#include "hstool/io/sweep.hpp"
#include "hstool/multibody/multibody.hpp"

namespace hstool::cli {

Command registerManipulability(CLI::App& app) {
  struct Opts {
    ConfigOptions c;
    std::string q, q_deg, axes, configurations, series;
    std::vector<std::string> grid;
    std::string point, direction, locked;
    bool optimize = false;
    int iterations = 3000;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("manipulability", "posture quality: Yoshikawa, condition, dynamic indices, effective masses, g(q), seed 003's F");
  sub->footer(
      "Examples:\n"
      "  hs-tool manipulability --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0 | jq .yoshikawa\n"
      "  hs-tool manipulability --config configs/robots/ur3e.json --axes trans --configurations q.csv --format csv\n"
      "Jacobian rows are [v; w] in the world frame.\n  hs-tool manipulability --config configs/scenarios/ur3e-scout-optimize.json "
      "--optimize --series F.csv");
  addConfigOptions(sub, o->c);
  auto* qo = sub->add_option("--q", o->q, "joint positions (rad), comma-separated");
  sub->add_option("--q-deg", o->q_deg, "joint positions in degrees, comma-separated")->excludes(qo);
  sub->add_option("--axes", o->axes, "Jacobian rows: all, trans, rot, xy, planar")
      ->check(CLI::IsMember({"all", "trans", "rot", "xy", "planar"}));
  sub->add_option("--configurations", o->configurations, "CSV of configurations (q_<joint> columns): one output row each");
  sub->add_option("--point", o->point, "the point: LINK or LINK:x,y,z (link frame, m); default the tool");
  sub->add_option("--direction", o->direction, "a direction (world) for the effective mass: x,y,z");
  sub->add_option("--locked", o->locked, "joints held for the dynamic indices: j1,j2,...");
  sub->add_option("--grid", o->grid,
                  "a grid over joint values: JOINT=FROM:TO:STEP or JOINT=A,B,C (rad; JOINT_deg=... in degrees), repeatable");
  sub->add_flag("--optimize", o->optimize,
                "seed 003's null-space posture optimizer: raise F while holding the tool pose (the base moves too)");
  sub->add_option("--iterations", o->iterations, "iteration limit of --optimize")->check(CLI::Range(1, 1000000))->default_val(3000);
  sub->add_option("--series", o->series, "with --optimize: CSV of the objective F per iteration");
  return {sub, [o]() {
            Scenario sc = loadWithOverrides(o->c);
            applyQOption(sc, o->q, o->q_deg, /*check_limits=*/true);
            ManipulabilityOptions opts = parseManipulabilityOptions(sc);
            if (!o->axes.empty()) opts.axes = *taskAxesFromString(o->axes);  // the command line wins (CLI11 checked the name)
            if (!o->point.empty()) {
              auto colon = o->point.find(':');
              std::string link = o->point.substr(0, colon);
              if (sc.robot.linkIndex(link) < 0) throw InputError("--point", "", unknownName("link", link, sc.robot.linkNames()));
              opts.link = link;
              opts.point_link_m = Eigen::Vector3d::Zero();
              if (colon != std::string::npos) {
                auto p = parseNumberList(o->point.substr(colon + 1), "--point");
                if (p.size() != 3) throw InputError("--point", "", "expected LINK:x,y,z");
                opts.point_link_m = Eigen::Vector3d(p[0], p[1], p[2]);
              }
            }
            if (!o->direction.empty()) {
              auto d = parseNumberList(o->direction, "--direction");
              Eigen::Vector3d u(d.size() == 3 ? Eigen::Vector3d(d[0], d[1], d[2]) : Eigen::Vector3d::Zero());
              if (d.size() != 3 || u.norm() < 1e-12) throw InputError("--direction", "", "expected a non-zero x,y,z");
              opts.directions = {u.normalized()};
            }
            if (!o->locked.empty()) {
              opts.locked_joints.clear();
              std::stringstream ss(o->locked);
              std::string n;
              while (std::getline(ss, n, ',')) {
                int j = sc.robot.jointIndex(n);
                if (j < 0) throw InputError("--locked", "", unknownName("joint", n, sc.robot.jointNames()));
                opts.locked_joints.push_back(j);
              }
            }
            if (o->optimize) {
              if (!opts.W_lim) {  // the objective needs W_lim: an input that is missing, named where it can be given
                if (sc.blocks.count("manipulability"))
                  throw InputError(sc.file, "/manipulability", "--optimize maximizes seed 003's F, which needs " + opts.W_lim_missing);
                throw InputError("--optimize", "", "maximizes seed 003's F, which needs " + opts.W_lim_missing);
              }
              OptimizeOptions oo;
              oo.max_iterations = o->iterations;
              PostureOptimization r = optimizePosture(sc.robot, sc.state, opts, oo);
              for (const auto& w : r.warnings) std::cerr << "hs-tool: warning: " << w << "\n";
              writeText(toJsonText(optimizationToJson(sc.robot, r)), o->c.output);
              if (!o->series.empty()) {
                Table t;
                t.header = {"iteration", "F"};
                for (size_t i = 0; i < r.history_F.size(); ++i) t.rows.push_back({static_cast<double>(i), r.history_F[i]});
                writeText(toCsvText(t), o->series);
              }
              return 0;
            }
            std::vector<RobotState> states{sc.state};
            if (!o->configurations.empty()) states = readTrajectoryCsv(o->configurations, sc.robot, sc.state);
            if (!o->grid.empty()) {
              if (!o->configurations.empty()) throw InputError("--grid", "", "give either --grid or --configurations");
              std::vector<SweepAxis> axes;
              std::vector<std::pair<int, double>> joint_scale;
              for (const auto& g : o->grid) {
                SweepAxis a = parseSweep(g);
                std::string name = a.key;
                double scale = 1;
                if (name.size() > 4 && name.compare(name.size() - 4, 4, "_deg") == 0) {
                  name = name.substr(0, name.size() - 4);
                  scale = M_PI / 180;
                }
                int j = sc.robot.jointIndex(name);
                if (j < 0) throw InputError("--grid", "", unknownName("joint", name, sc.robot.jointNames()));
                joint_scale.push_back({j, scale});
                axes.push_back(a);
              }
              states.clear();
              for (const auto& point : sweepGrid(axes)) {
                RobotState st = sc.state;
                for (size_t k = 0; k < point.size(); ++k) {
                  double v = std::strtod(point[k].value.c_str(), nullptr) * joint_scale[k].second;
                  const auto& L = sc.robot.joints[static_cast<size_t>(joint_scale[k].first)].limits;
                  if (v < L.lower - 1e-12 || v > L.upper + 1e-12)
                    throw InputError("--grid", "",
                                     "joint '" + sc.robot.joints[static_cast<size_t>(joint_scale[k].first)].name + "' at " + fmtNum(v) +
                                         " is outside its limits");
                  st.q[static_cast<Eigen::Index>(joint_scale[k].first)] = v;
                }
                states.push_back(st);
              }
            }
            Multibody mb(sc.robot);  // one system for every configuration
            if (o->c.format == "csv") {
              Table t;
              t.header = {"sample"};
              for (const auto& h : manipulabilityCsvHeader()) t.header.push_back(h);
              for (size_t i = 0; i < states.size(); ++i) {
                std::vector<Table::Cell> row{static_cast<double>(i)};
                for (auto& c : manipulabilityCsvRow(analyseManipulability(mb, states[i], opts))) row.push_back(c);
                t.rows.push_back(std::move(row));
              }
              writeText(toCsvText(t), o->c.output);
            } else if (states.size() == 1) {
              writeText(toJsonText(manipulabilityToJson(sc.robot, analyseManipulability(mb, states[0], opts))), o->c.output);
            } else {
              OJson arr = OJson::array();
              for (const auto& s : states) arr.push_back(manipulabilityToJson(sc.robot, analyseManipulability(mb, s, opts)));
              writeText(toJsonText(arr), o->c.output);
            }
            return 0;
          }};
}

}  // namespace hstool::cli
