#include "fuzz_targets.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <typeinfo>

#include "hstool/analyses/admittance.hpp"
#include "hstool/analyses/cover.hpp"
#include "hstool/analyses/impact.hpp"
#include "hstool/analyses/impedance.hpp"
#include "hstool/analyses/info.hpp"
#include "hstool/analyses/manipulability.hpp"
#include "hstool/analyses/passive_select.hpp"
#include "hstool/analyses/recovery.hpp"
#include "hstool/analyses/speed_limit.hpp"
#include "hstool/core/error.hpp"
#include "hstool/model/config.hpp"

#ifndef HSTOOL_SOURCE_DIR
#error "HSTOOL_SOURCE_DIR must name the source tree (for configs/robots)"
#endif

namespace hstool::fuzz {
namespace fs = std::filesystem;

namespace {

/// A per-process scratch tree: scenarios/ (where the input goes), robots -> configs/robots,
/// data -> tests/cli/data.
const fs::path& scratch() {
  static const fs::path dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "hstool-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) std::abort();
    fs::path d = tmpl;
    fs::create_directories(d / "scenarios");
    fs::create_directory_symlink(fs::path(HSTOOL_SOURCE_DIR) / "configs" / "robots", d / "robots");
    fs::create_directory_symlink(fs::path(HSTOOL_SOURCE_DIR) / "tests" / "cli" / "data", d / "data");
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

std::string writeInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = (scratch() / "scenarios" / name).string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs one step; the expected errors end it, anything else is a finding.
template <class F>
void clean(const char* what, F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const AnalysisError&) {
  } catch (const OutputError&) {
  } catch (const std::exception& e) {
    std::cerr << "hs-tool fuzz: " << what << ": an exception of another type (" << typeid(e).name()
              << ") would reach the user: " << e.what() << "\n";
    std::abort();
  }
}

void runBlocks(const Scenario& sc, bool analyse) {
  clean("info", [&] {
    if (analyse) analyseInfo(sc.robot, sc.state);
  });
  if (sc.blocks.count("impact"))
    clean("impact", [&] {
      ImpactOptions o = parseImpactOptions(sc);
      if (!analyse) return;
      o.duration_s = std::min(o.duration_s, 0.3);  // a hit's first peak is in the first tenths of a second
      analyseImpact(sc.robot, sc.state, o);
    });
  clean("speed_limit", [&] {
    SpeedLimitOptions o = parseSpeedLimitOptions(sc);
    if (analyse) analyseSpeedLimit(sc.robot, {sc.state}, o);
  });
  if (sc.blocks.count("cover_thickness")) clean("cover_thickness", [&] { parseCoverThicknessOptions(sc); });
  clean("passive_select", [&] { parsePassiveSelectOptions(sc); });
  clean("manipulability", [&] {
    ManipulabilityOptions o = parseManipulabilityOptions(sc);
    if (analyse) analyseManipulability(sc.robot, sc.state, o);
  });
  if (sc.blocks.count("recovery"))
    clean("recovery", [&] {
      RecoveryOptions o = parseRecoveryOptions(sc);
      if (!analyse) return;
      o.simulate = false;  // the plan and its checks; the verifying simulation takes seconds
      planRecovery(sc.robot, stateAfterImpact(sc), o);
    });
  if (sc.blocks.count("admittance"))
    clean("admittance", [&] {
      AdmittanceOptions o = parseAdmittanceOptions(sc);
      if (analyse) analyseAdmittance(sc.robot, sc.state, o);
    });
  if (sc.blocks.count("impedance"))
    clean("impedance", [&] {
      ImpedanceOptions o = parseImpedanceOptions(sc);
      if (!analyse) return;
      o.duration_s = std::min(o.duration_s, 0.2);
      analyseImpedance(sc.robot, sc.state, o);
    });
}

}  // namespace

void fuzzConfig(const uint8_t* data, size_t size, bool analyse) {
  const std::string path = writeInput(data, size, "input.json");
  Scenario sc;
  bool loaded = false;
  clean("load", [&] {
    sc = loadConfig(path);
    loaded = true;
  });
  if (loaded) runBlocks(sc, analyse);
}

void fuzzCsv(const uint8_t* data, size_t size) {
  const std::string path = writeInput(data, size, "input.csv");
  static const RobotModel robot = [] {
    RobotModel r;
    bool ok = false;
    clean("robot", [&] {
      r = loadRobot((fs::path(HSTOOL_SOURCE_DIR) / "tests" / "cli" / "data" / "two-link.json").string());
      ok = true;
    });
    if (!ok) std::abort();
    return r;
  }();
  RobotState s;
  s.q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof()));
  s.qdot = s.q;
  clean("trajectory", [&] { readTrajectoryCsv(path, robot, s); });
  clean("force profile", [&] { readAdmittanceCsv(path, false); });
  clean("velocity profile", [&] { readAdmittanceCsv(path, true); });
}

}  // namespace hstool::fuzz
