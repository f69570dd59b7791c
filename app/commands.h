// The `fasp` subcommands. Each file app/cmd_<name>.cpp registers one subcommand on the
// CLI11 app; the command only wires modules together (no algorithms here).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/scenario/scenario.h"

namespace fasp::app {

/// Bad input detected by a command (exit status 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "--risk X must be in [1e-12, 1) ..." for a --risk option outside sim::kMinRisk..1.
std::string RiskRangeMessage(double risk);

/// How the commands read scenario files: named vehicles (`vehicle = "van"`) are also looked
/// up in the shipped assets/vehicles/ (after the folders next to the file).
sim::ReadOptions ScenarioReadOptions();

/// The --jobs help of the commands that run Monte Carlo batches; mentions mpirun only when
/// fasp was built with MPI (dist::BuiltWithMpi).
std::string JobsHelp();
/// Under mpirun the runs are distributed over ranks: said in the command's help footer,
/// only when fasp was built with MPI.
void AddMpiFooter(CLI::App* cmd);

/// `--braking-model NAME`: overrides controller.braking_model; the allowed names are every
/// controller::BrakingModel (one list, so a new model is accepted by every command).
CLI::Option* AddBrakingModelOption(CLI::App* cmd, std::string* name);

/// `--solver NAME` with `help`: the allowed names are controller::SolverNames() (one list,
/// so a new backend is accepted by every command).
CLI::Option* AddSolverOption(CLI::App* cmd, std::string* name, const std::string& help);

/// A registered subcommand: returns the process exit status.
using Action = std::function<int()>;

Action RegisterRisk(CLI::App& app);
Action RegisterGp(CLI::App& app);
Action RegisterMpc(CLI::App& app);
Action RegisterRun(CLI::App& app);
Action RegisterMc(CLI::App& app);
Action RegisterFigures(CLI::App& app);
Action RegisterReport(CLI::App& app);
Action RegisterPaper(CLI::App& app);
Action RegisterCalibrate(CLI::App& app);
Action RegisterMerge(CLI::App& app);
Action RegisterKeys(CLI::App& app);
Action RegisterEstimation(CLI::App& app);
Action RegisterRareEvent(CLI::App& app);
Action RegisterFalsify(CLI::App& app);
Action RegisterAccStudy(CLI::App& app);
Action RegisterMisclass(CLI::App& app);

}  // namespace fasp::app
