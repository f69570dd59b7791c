// fasp — friction-aware speed planning: the command line. Exit status: 0 success,
// 1 runtime failure, 2 bad input (scenario errors, bad values, missing paths).
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "app/assets_dir.h"
#include "app/build_info.h"
#include "app/commands.h"
#include "controller/solver_factory.h"
#include "controller/supervisor.h"
#include "dist/mpi_context.h"
#include "render/render_error.h"
#include "sim/scenario/scenario.h"

namespace fasp::app {

std::string RiskRangeMessage(double risk) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "--risk %.6g must be in [%g, 1) (below %g, 1 - risk is too coarse in double precision for "
                "the quantile z_{1-risk})",
                risk, sim::kMinRisk, sim::kMinRisk);
  return buf;
}

std::string JobsHelp() {
  return dist::BuiltWithMpi()
             ? "Worker threads per process (default: all cores; under mpirun: the node's cores / its ranks)"
             : "Worker threads (default: all cores)";
}

void AddMpiFooter(CLI::App* cmd) {
  if (!dist::BuiltWithMpi()) return;
  cmd->footer(
      "Under `mpirun -n R` the runs of every batch are distributed over R ranks x --jobs threads (dynamic "
      "chunks); rank 0 gathers and writes, and the results are byte-identical to one process.");
}

CLI::Option* AddBrakingModelOption(CLI::App* cmd, std::string* name) {
  std::vector<std::string> names;
  for (controller::BrakingModel m : controller::kBrakingModels) names.emplace_back(controller::ToString(m));
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return cmd->add_option("--braking-model", *name, "Override controller.braking_model (" + list + ")")
      ->check(CLI::IsMember(names));
}

CLI::Option* AddSolverOption(CLI::App* cmd, std::string* name, const std::string& help) {
  return cmd->add_option("--solver", *name, help)->check(CLI::IsMember(controller::SolverNames()));
}

sim::ReadOptions ScenarioReadOptions() {
  sim::ReadOptions o;
  o.vehicle_dirs.push_back(std::filesystem::path(DefaultAssetsDir()) / "vehicles");
  o.surface_classes = std::filesystem::path(DefaultAssetsDir()) / "roads" / "surface_classes.toml";
  return o;
}

}  // namespace fasp::app

namespace {

// Under MPI every rank runs the same command and meets the same bad input: rank 0 says it,
// and the ranks end together (dist::FinalizeAfterFailure aborts the job when some rank is
// still busy, e.g. waiting for work from a rank 0 that failed alone).
int Fail(const char* kind, const std::exception& e, int code) {
  if (fasp::dist::Size() == 1) {
    std::cerr << "fasp: " << kind << ": " << e.what() << '\n';
    return code;
  }
  const std::string message = std::string(kind) + ": " + e.what();
  if (fasp::dist::IsRoot()) std::cerr << "fasp: " << message << '\n';
  fasp::dist::FinalizeAfterFailure(code, fasp::dist::IsRoot() ? "" : message);
}

int RunMain(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  // MPI only when started by mpirun/srun (dist/mpi_context.h); otherwise one process.
  fasp::dist::Init(&argc, &argv);
  const int code = RunMain(argc, argv);
  fasp::dist::Finalize();
  return code;
}

namespace {

int RunMain(int argc, char** argv) {
  CLI::App app{
      "fasp — friction-aware speed planning with Gaussian-process friction and a "
      "chance-constrained MPC (Karyotakis et al.)."};
  app.set_version_flag("--version", std::string("fasp ") + fasp::app::BuildVersion() + " (git " +
                                        fasp::app::BuildGitCommit() + ")");
  app.require_subcommand(1);

  std::map<CLI::App*, fasp::app::Action> actions;
  auto add = [&](fasp::app::Action (*reg)(CLI::App&)) {
    size_t before = app.get_subcommands({}).size();
    fasp::app::Action action = reg(app);
    actions[app.get_subcommands({})[before]] = std::move(action);
  };
  add(&fasp::app::RegisterRisk);
  add(&fasp::app::RegisterGp);
  add(&fasp::app::RegisterMpc);
  add(&fasp::app::RegisterRun);
  add(&fasp::app::RegisterMc);
  add(&fasp::app::RegisterFigures);
  add(&fasp::app::RegisterReport);
  add(&fasp::app::RegisterPaper);
  add(&fasp::app::RegisterCalibrate);
  add(&fasp::app::RegisterMerge);
  add(&fasp::app::RegisterKeys);
  add(&fasp::app::RegisterEstimation);
  add(&fasp::app::RegisterRareEvent);
  add(&fasp::app::RegisterFalsify);
  add(&fasp::app::RegisterAccStudy);
  add(&fasp::app::RegisterMisclass);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help, version and usage errors: every rank parsed the same arguments; rank 0 prints.
    const bool quiet = !fasp::dist::IsRoot();
    std::ostringstream out, err;
    const int code = app.exit(e, quiet ? out : std::cout, quiet ? err : std::cerr);
    return (dynamic_cast<const CLI::CallForHelp*>(&e) || dynamic_cast<const CLI::CallForAllHelp*>(&e) ||
            dynamic_cast<const CLI::CallForVersion*>(&e))
               ? code
               : 2;
  }
  try {
    for (auto& [sub, action] : actions) {
      if (!sub->parsed()) continue;
      const std::string name = sub->get_name();
      if (fasp::dist::Size() > 1 && name != "mc" && name != "calibrate" && name != "paper" &&
          name != "rare-event") {
        throw fasp::app::UsageError("fasp " + name +
                                    " does not distribute over MPI ranks (only mc, calibrate, "
                                    "paper and rare-event do): run it without mpirun, or with -n 1");
      }
      return action();
    }
  } catch (const fasp::sim::ScenarioError& e) {
    return Fail("error", e, 2);
  } catch (const fasp::app::UsageError& e) {
    return Fail("error", e, 2);
  } catch (const fasp::render::RenderError& e) {
    return Fail("error", e, 2);
  } catch (const std::invalid_argument& e) {
    return Fail("error", e, 2);
  } catch (const std::exception& e) {
    return Fail("failure", e, 1);
  }
  return 2;
}

}  // namespace
