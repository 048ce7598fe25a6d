// CLI wiring shared by the subcommands. No physics here: subcommands parse options, call lib/, write.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hstool/model/config.hpp"

namespace hstool::cli {

/// Options most subcommands share.
struct ConfigOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string format = "json";
  std::string output;
};

/// Adds --config (required), --set, --format, --output.
void addConfigOptions(CLI::App* sub, ConfigOptions& o, bool with_format = true);
/// Loads the config with the --set overrides applied.
Scenario loadWithOverrides(const ConfigOptions& o);
/// The same, for subcommands without --q: a robot file's q = 0 must be within the joint limits.
Scenario loadChecked(const ConfigOptions& o);

/// Applies --q / --q-deg (comma-separated, one per arm joint; degrees for revolute joints with
/// --q-deg) to the scenario's state; `check_limits` refuses values outside the joint limits.
void applyQOption(Scenario& sc, const std::string& q, const std::string& q_deg, bool check_limits);

/// A subcommand: its CLI11 app and what runs when it was chosen (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command registerInfo(CLI::App& app);
Command registerValidate(CLI::App& app);
Command registerImpact(CLI::App& app);
Command registerSpeedLimit(CLI::App& app);
Command registerAssess(CLI::App& app);
Command registerLimits(CLI::App& app);
Command registerCoverThickness(CLI::App& app);
Command registerPassiveSelect(CLI::App& app);
Command registerManipulability(CLI::App& app);
Command registerRecoveryPlan(CLI::App& app);
Command registerAdmittance(CLI::App& app);
Command registerImpedance(CLI::App& app);
Command registerImportUrdf(CLI::App& app);

}  // namespace hstool::cli
