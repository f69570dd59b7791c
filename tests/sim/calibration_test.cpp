// Calibration suite and hit attribution: the attribution columns of runs.csv are
// consistent with their definition and with an independent computation of the true and the
// planned friction work; the suite's table agrees with the per-road summaries; the braking
// models are selectable and the paper's literal scheme is the struct default.
#include "sim/studies/calibration.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "results/run_record.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

using fasp::testing::TempDir;
using fasp::testing::WriteFile;

namespace {

namespace fs = std::filesystem;

// A short, hard AEB road (Matérn ℓ = 8 m, wet, 25 m) and a uniform one, two risks each.
const char* kMaternRoad = R"([scenario]
name = "matern wet"
mode = "aeb"
initial_speed_kph = 50.0
[friction]
lower = 0.4
upper = 0.7
length_scale_m = 8.0
[controller]
ref_speed_kph = 55.0
[aeb]
braking_start_m = 40.0
stop_at_m = 65.0
cruise_stopping_distance_m = 25.0
[sim]
max_time_s = 30.0
road_length_m = 110.0
[[sweep]]
key = "controller.risk"
values = [0.1, 0.3]
)";

const char* kUniformRoad = R"([scenario]
name = "uniform damp"
mode = "aeb"
initial_speed_kph = 60.0
[friction]
lower = 0.6
upper = 1.0
spatially_uniform = true
[aeb]
braking_start_m = 40.0
stop_at_m = 70.0
[sim]
max_time_s = 30.0
road_length_m = 120.0
[[sweep]]
key = "controller.risk"
values = [0.1, 0.3]
)";

}  // namespace

TEST_CASE("hit attribution columns are consistent with their definition and an independent computation") {
  const TempDir dir("attr");
  WriteFile(dir / "a_matern.toml", kMaternRoad);
  WriteFile(dir / "b_uniform.toml", kUniformRoad);
  fasp::sim::CalibrationOptions o;
  o.mc.runs = 30;
  o.mc.seed = 3;
  o.mc.jobs = 2;
  o.mc.progress = false;
  o.braking_model = fasp::controller::BrakingModel::kPaper;  // the scheme with hits of both kinds
  const fs::path out = dir / "out";
  const auto result = fasp::sim::RunCalibration(fasp::sim::SuiteFiles(dir), o, out);
  REQUIRE(result.rows.size() == 4);
  REQUIRE(fs::exists(out / "calibration.csv"));
  REQUIRE(fs::exists(out / "calibration.json"));

  long friction_hits_seen = 0, controller_hits_seen = 0, checked = 0;
  for (const auto& row : result.rows) {
    const fasp::sim::ScenarioSet set = fasp::sim::LoadScenarioFile(dir / (row.road + ".toml"));
    const fasp::sim::Scenario* sc = nullptr;
    for (const auto& c : set.combinations)
      if (c.label == row.label) sc = &c;
    REQUIRE(sc != nullptr);
    fs::path runs_csv;
    {
      std::ifstream in(out / row.road / "table.json");
      const nlohmann::json table = nlohmann::json::parse(in);
      for (const auto& t : table["rows"])
        if (t["label"] == row.label) runs_csv = out / row.road / t["dir"].get<std::string>() / "runs.csv";
    }
    REQUIRE(!runs_csv.empty());
    // The reader checks hit_cause against hit and friction_event.
    const std::vector<fasp::results::RunRecord> runs = fasp::results::ReadRunsCsv(runs_csv);
    REQUIRE(runs.size() == 30);
    long hits = 0, events = 0, fh = 0, ch = 0;
    fasp::gp::FrictionField field(sc->friction);
    fasp::sim::ClosedLoop loop(*sc, field);
    // The planner's quantile, independently: mean by the envelope's closed form and the
    // Matérn/uniform std from the field, z from the normal quantile.
    const fasp::gp::WorkStats w =
        field.Work(sc->aeb.braking_start_m, sc->aeb.stop_at_m, sc->aeb.braking_start_m);
    const double quantile =
        w.mean_J_per_kg - fasp::gp::NormalQuantile(1.0 - sc->controller.risk) * w.std_J_per_kg;
    for (const fasp::results::RunRecord& run : runs) {
      const bool hit = run.metrics.hit;
      const bool event = run.metrics.friction_event;
      const double wt = run.metrics.braking_work_true_J_per_kg,
                   wq = run.metrics.braking_work_quantile_J_per_kg;
      // Definition: an event is true work below the quantile.
      CHECK(event == (wt < wq));
      CHECK(wq == Approx(quantile).epsilon(1e-5));
      // True work by an independent quadrature of the run's truth (fine midpoint rule).
      const auto truth = loop.SampleTruth(run.seed);
      const int n = 6000;
      const double a = sc->aeb.braking_start_m, b = sc->aeb.stop_at_m;
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += truth.At(a + (i + 0.5) * (b - a) / n);
      CHECK(wt == Approx(9.81 * sum * (b - a) / n).epsilon(1e-4));
      hits += hit;
      events += event;
      fh += hit && event;
      ch += hit && !event;
      ++checked;
    }
    CHECK(row.hits == hits);
    CHECK(row.friction_events == events);
    CHECK(row.hits_friction == fh);
    CHECK(row.hits_controller == ch);
    friction_hits_seen += fh;
    controller_hits_seen += ch;
  }
  CHECK(checked == 120);
  // The hard road under the paper's scheme has hits (the test exercises the hit columns).
  CHECK(friction_hits_seen + controller_hits_seen > 0);
}

TEST_CASE("calibration rows judge the promise against the Monte Carlo tolerance") {
  fasp::sim::Scenario s = fasp::sim::ParseScenario(kUniformRoad, "u.toml").combinations[0];
  fasp::results::McSummary sm;
  sm.runs = 1000;
  sm.hits = 128;
  sm.friction_events = 100;
  sm.hits_friction = 100;
  sm.hits_controller = 28;
  fasp::sim::CalibrationRow r = fasp::sim::CalibrationRowFrom("u", s, sm);
  // α = 10 %, N = 1000: tolerance 0.1 + 3·sqrt(0.09/1000) = 0.128460.
  CHECK(r.upper_tolerance == Approx(0.1 + 3.0 * std::sqrt(0.09 / 1000)).epsilon(1e-12));
  CHECK(r.holds);
  sm.hits = 129;
  CHECK_FALSE(fasp::sim::CalibrationRowFrom("u", s, sm).holds);
  sm.hits = 2;  // 0.2 % < 0.3 α − 3σ = 0.0015: needlessly conservative on a uniform road
  CHECK_FALSE(fasp::sim::CalibrationRowFrom("u", s, sm).too_conservative);
  sm.hits = 1;
  CHECK(fasp::sim::CalibrationRowFrom("u", s, sm).too_conservative);
  // JSON round trip.
  const auto back =
      fasp::sim::CalibrationRowsFromJson(nlohmann::json::parse(fasp::sim::CalibrationJson({r}).dump()));
  REQUIRE(back.size() == 1);
  CHECK(back[0].hits == r.hits);
  CHECK(back[0].upper_tolerance == Approx(r.upper_tolerance));
}

TEST_CASE("braking models: paper is the struct default, names round-trip, the scenario key selects") {
  CHECK(fasp::controller::SupervisorOptions{}.braking_model == fasp::controller::BrakingModel::kPaper);
  for (const char* name :
       {"paper", "abs", "pointwise_tail", "pointwise_tail_abs", "whole_stop", "abs_tight", "abs_full"}) {
    fasp::controller::BrakingModel m{};
    REQUIRE(fasp::controller::ParseBrakingModel(name, &m));
    CHECK(fasp::controller::ToString(m) == name);
  }
  fasp::controller::BrakingModel m{};
  CHECK_FALSE(fasp::controller::ParseBrakingModel("optimistic", &m));
  const std::string base =
      "[scenario]\nname = \"x\"\nmode = \"aeb\"\ninitial_speed_kph = 50\n"
      "[friction]\nlower = 0.6\nupper = 1.0\n[controller]\n";
  CHECK(
      fasp::sim::ParseScenario(base + "braking_model = \"abs\"\n", "x.toml").base.controller.braking_model ==
      fasp::controller::BrakingModel::kAbs);
  CHECK(fasp::sim::ParseScenario(base, "x.toml").base.controller.braking_model ==
        fasp::sim::kDefaultBrakingModel);
  CHECK_THROWS_AS(fasp::sim::ParseScenario(base + "braking_model = \"fast\"\n", "x.toml"),
                  fasp::sim::ScenarioError);
  CHECK_THROWS_AS(fasp::sim::ParseScenario(base + "abs_demand_mps2 = 0\n", "x.toml"),
                  fasp::sim::ScenarioError);
}

TEST_CASE("a missing or empty suite folder is bad input") {
  CHECK_THROWS_AS(fasp::sim::SuiteFiles("/nonexistent/fasp-suite"), fasp::sim::ScenarioError);
  const TempDir dir("empty");
  CHECK_THROWS_AS(fasp::sim::SuiteFiles(dir), fasp::sim::ScenarioError);
}
