// friction.observations_csv: the rows of a CSV file give the results the same entries give
// written in TOML ([[friction.observations]], or [[friction.reports]] with an age_s column),
// and every bad line is an error at file:line:column with the column and the value.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;

using fasp::testing::ReadFile;
using fasp::testing::TempDir;
using fasp::testing::WriteFile;

namespace {

// ACC on snow with a Matérn field: observations move the posterior, the bounds and the plan.
const std::string kAccObservations = R"([scenario]
name = "acc observations"
mode = "acc"
initial_speed_kph = 70

[friction]
lower = 0.3
upper = 0.5
length_scale_m = 15
)";

struct Batch {
  std::string runs_csv;
  nlohmann::json summary;
};

Batch RunBatch(const fasp::sim::Scenario& s, const fs::path& out) {
  fs::create_directories(out);
  fasp::sim::McOptions o;
  o.runs = 6;
  o.seed = 3;
  o.jobs = 2;
  o.progress = false;
  fasp::sim::RunMonteCarlo(s, o, out);
  return {ReadFile(out / "runs.csv"), nlohmann::json::parse(ReadFile(out / "summary.json"))};
}

// The summary without what names the scenario's text (its hash, its parameter list).
nlohmann::json Results(nlohmann::json j) {
  j.erase("scenario_hash");
  j.erase("parameters");
  return j;
}

std::string ObservationFileErrorOf(const fs::path& scenario) {
  try {
    fasp::sim::LoadScenarioFile(scenario);
  } catch (const fasp::sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("observations from a CSV file give byte-identical runs to the same observations in TOML") {
  const TempDir d("obs");
  WriteFile(d / "toml.toml", kAccObservations + R"(
[[friction.observations]]
at_m = 120.5
mu = 0.41
noise_std = 0.02

[[friction.observations]]
at_m = 180
mu = 0.15
noise_std = 0.05

[[friction.observations]]
at_m = 2.5e2
mu = 0.35
noise_std = 0.1
)");
  // Comments, blank lines, blanks around values, CRLF line ends, the same numbers spelt as
  // the TOML file spells them.
  WriteFile(d / "fleet.csv",
            "# survey 2024\r\n\r\nat_m , mu,noise_std\r\n120.5,0.41,0.02  # first\r\n180,0.15,0.05\r\n"
            "2.5e2, 0.35 ,0.1\r\n");
  WriteFile(d / "csv.toml", kAccObservations + "observations_csv = \"fleet.csv\"\n");
  WriteFile(d / "none.toml", kAccObservations);

  const auto from_toml = fasp::sim::LoadScenarioFile(d / "toml.toml").base;
  const auto from_csv = fasp::sim::LoadScenarioFile(d / "csv.toml").base;
  REQUIRE(from_csv.friction.observations.size() == 3);
  CHECK(from_csv.observations_from_csv == 3);
  for (size_t i = 0; i < 3; ++i) {
    CHECK(from_csv.friction.observations[i].at_m == from_toml.friction.observations[i].at_m);
    CHECK(from_csv.friction.observations[i].mu == from_toml.friction.observations[i].mu);
    CHECK(from_csv.friction.observations[i].noise_std == from_toml.friction.observations[i].noise_std);
  }
  const Batch a = RunBatch(from_toml, d / "out-toml");
  const Batch b = RunBatch(from_csv, d / "out-csv");
  const Batch none = RunBatch(fasp::sim::LoadScenarioFile(d / "none.toml").base, d / "out-none");
  CHECK(a.runs_csv == b.runs_csv);
  CHECK(Results(a.summary) == Results(b.summary));
  // The observations do change the runs (else the comparison above proves nothing).
  CHECK(a.runs_csv != none.runs_csv);

  // The summary names the file and its content hash instead of listing its rows.
  CHECK(b.summary["parameters"]["friction.observations_csv"] == "fleet.csv");
  CHECK(b.summary["parameters"].contains("friction.observations_csv_content_hash"));
  CHECK_FALSE(b.summary["parameters"].contains("friction.observations[0].at_m"));
  CHECK(a.summary["parameters"].contains("friction.observations[0].at_m"));
  CHECK_FALSE(a.summary["parameters"].contains("friction.observations_csv"));

  // Another content under the same name is another scenario (hash, and the batch key).
  WriteFile(d / "fleet.csv", "at_m,mu,noise_std\n120.5,0.41,0.02\n180,0.15,0.05\n250,0.36,0.1\n");
  const auto changed = fasp::sim::LoadScenarioFile(d / "csv.toml").base;
  CHECK(fasp::sim::ScenarioHash(changed) != fasp::sim::ScenarioHash(from_csv));
  CHECK(fasp::sim::EffectiveParameters(changed) != fasp::sim::EffectiveParameters(from_csv));
}

TEST_CASE("a CSV file with an age_s column gives the runs of the same [[friction.reports]]") {
  const TempDir d("rep");
  WriteFile(d / "toml.toml", kAccObservations + R"(
[[friction.reports]]
at_m = 150
mu = 0.2
noise_std = 0.03
age_s = 600

[[friction.reports]]
at_m = 190
mu = 0.18
noise_std = 0.05
age_s = 0
)");
  WriteFile(d / "reports.csv", "age_s,at_m,mu,noise_std\n600,150,0.2,0.03\n0,190,0.18,0.05\n");
  WriteFile(d / "csv.toml", kAccObservations + "observations_csv = \"reports.csv\"\n");
  const auto from_toml = fasp::sim::LoadScenarioFile(d / "toml.toml").base;
  const auto from_csv = fasp::sim::LoadScenarioFile(d / "csv.toml").base;
  REQUIRE(from_csv.reports.size() == 2);
  CHECK(from_csv.friction.observations.empty());
  CHECK(from_csv.reports[0].age_s == 600.0);
  const Batch a = RunBatch(from_toml, d / "out-toml");
  const Batch b = RunBatch(from_csv, d / "out-csv");
  CHECK(a.runs_csv == b.runs_csv);
  CHECK(Results(a.summary) == Results(b.summary));
}

TEST_CASE("observations_csv is relative to the file that writes it, also through extends") {
  const TempDir d("rel");
  fs::create_directories(d / "base" / "data");
  WriteFile(d / "base" / "data" / "o.csv", "at_m,mu,noise_std\n10,0.4,0.05\n");
  WriteFile(d / "base" / "b.toml", kAccObservations + "observations_csv = \"data/o.csv\"\n");
  WriteFile(d / "top.toml", "extends = \"base/b.toml\"\n[controller]\nrisk = 0.2\n");
  const auto s = fasp::sim::LoadScenarioFile(d / "top.toml").base;
  REQUIRE(s.friction.observations.size() == 1);
  CHECK(s.friction.observations[0].at_m == 10.0);
  // The CSV file is one of the files read (its content hash heads the resolved text).
  CHECK(s.source_text.find("o.csv") != std::string::npos);
}

TEST_CASE("each bad line of an observation file is an error at file:line:column with the column and value") {
  const TempDir d("bad");
  WriteFile(d / "s.toml", kAccObservations + "observations_csv = \"o.csv\"\n");
  const std::string f = (d / "o.csv").string();
  auto error_for = [&](const std::string& csv) {
    WriteFile(d / "o.csv", csv);
    return ObservationFileErrorOf(d / "s.toml");
  };
  CHECK(error_for("at_m,mu,noise_std\n1,0.5,0.1\n2,abc,0.1\n") ==
        f + ":3:3: column 'mu': value \"abc\" is not a number");
  CHECK(error_for("at_m,mu,noise_std\n1,-0.1,0.1\n") ==
        f + ":2:3: column 'mu': value -0.1 is out of range; allowed (0, 10)");
  CHECK(error_for("at_m,mu,noise_std\n1,0.5,0\n") ==
        f + ":2:7: column 'noise_std': value 0 is out of range; allowed (0, inf)");
  CHECK(error_for("at_m,mu,noise_std\n1,0.5,nan\n") ==
        f + ":2:7: column 'noise_std': value \"nan\" is not a number");
  CHECK(error_for("at_m,mu,noise_std\n1,0.5\n") ==
        f + ":2:1: expected 3 comma-separated values (as the header names), got 2");
  CHECK(error_for("# nothing\n\n") ==
        f + ": no header line (expected a line at_m,mu,noise_std[,age_s], then one row per line)");
  CHECK(error_for("at_m,mu\n") ==
        f + ":1:1: the header has no column 'noise_std' (expected at_m,mu,noise_std[,age_s])");
  CHECK(error_for("at_m,mu,noise_std,speed\n") ==
        f + ":1:19: unknown column 'speed' in the header (expected at_m,mu,noise_std[,age_s])");
  CHECK(error_for("at_m,mu,mu\n") == f + ":1:9: column 'mu' appears twice in the header");
  CHECK(error_for("at_m,mu,noise_std,age_s\n1,0.5,0.1,-3\n") ==
        f + ":2:11: column 'age_s': value -3 is out of range; allowed [0, 1e9]");
  CHECK(error_for("at_m,mu,noise_std,age_s\n1,0.5,11,3\n") ==
        f + ":2:7: column 'noise_std': value 11 is out of range; allowed (0, 10] (a file with an age_s "
            "column holds "
            "fleet reports, as [[friction.reports]])");
  // A header alone is a file of no observations.
  WriteFile(d / "o.csv", "at_m,mu,noise_std\n");
  CHECK(fasp::sim::LoadScenarioFile(d / "s.toml").base.friction.observations.empty());
  // A missing file: at the key that names it.
  fs::remove(d / "o.csv");
  const std::string missing = ObservationFileErrorOf(d / "s.toml");
  CHECK(missing.find("s.toml:10:20: key 'friction.observations_csv': no such file \"o.csv\"") !=
        std::string::npos);
}
