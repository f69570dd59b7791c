// `fasp paper` low-risk stage (see paper_rare_event.h).
#include "app/paper_rare_event.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "dist/mpi_context.h"
#include "render/low_risk_figure.h"
#include "results/rare_event_file.h"
#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/rare_event.h"

namespace fasp::app {

bool RunLowRisk(const PaperOptions& o) {
  namespace fs = std::filesystem;
  struct Road {
    fs::path file;
    std::string label;
  };
  const std::vector<Road> roads = {
      {o.assets_dir / "calibration" / "aeb_02_matern15_damp_60kph_30m.toml",
       "Matérn 15 m damp road, default model"},
  };
  const double risks[] = {1e-3, 1e-6};
  const fs::path root = o.out_dir / "rare_event";
  std::vector<render::LowRiskPoint> points;
  for (const Road& road : roads) {
    const sim::ScenarioSet set = sim::LoadScenarioFile(road.file, ScenarioReadOptions());
    std::vector<results::RareEventTableRow> table;
    for (double risk : risks) {
      sim::Scenario sc = set.base;
      sc.controller.risk = risk;
      if (!o.solver.empty()) sc.solver = o.solver;
      sim::RareEventOptions ro;
      // Capped by the job's runs (a reduced job, e.g. CI's --runs 50, gets a reduced stage).
      ro.runs = std::min(o.rare_event_runs, std::max(100, o.runs));
      ro.level_runs = std::max(50, ro.runs / 2);
      ro.seed = o.seed;
      sim::McOptions batch;
      batch.jobs = o.jobs;
      char label[32];
      std::snprintf(label, sizeof label, "risk %.0e", risk);
      batch.progress_label = road.file.stem().string() + " " + label;
      sim::RareEventRun run;
      try {
        run = sim::RunRareEvent(sc, ro, batch);
      } catch (const sim::RareEventInterrupted&) {
        return false;
      }
      if (!dist::IsRoot()) continue;
      const std::string slug = sim::Slug(label);
      results::WriteRareEventFolder(root / road.file.stem() / slug, run.summary, run.rows);
      points.push_back({road.label, risk, run.summary.hit.p, run.summary.hit.lo, run.summary.hit.hi});
      table.push_back({label, slug, std::move(run.summary)});
    }
    if (dist::IsRoot()) results::WriteRareEventTable(root / road.file.stem(), road.label, table);
  }
  if (dist::IsRoot()) {
    render::DrawLowRiskFigure(points, "Hit probability at low risk (cross-entropy importance sampling)",
                              root / "low_risk.png");
  }
  return true;
}

}  // namespace fasp::app
