// [truth] profile_csv / profiles_dir: measured roads as the Monte Carlo truth. A constant
// profile drives exactly the constant road a degenerate truth envelope samples; run k drives
// profile k mod n in sorted name order; profiles are read onto the sampler's grid; bad files
// are errors at file:line:column.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "results/run_record.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;

using fasp::testing::ReadFile;
using fasp::testing::TempDir;
using fasp::testing::WriteFile;

namespace {

// AEB on damp asphalt (§IX) with the own estimator on and a fleet report without a value
// (simulated from the truth with its noise): the sensors' and the report's noise are the
// random inputs that remain when the road is fixed.
const std::string kAeb = R"([scenario]
name = "measured"
mode = "aeb"
initial_speed_kph = 60

[friction]
lower = 0.6
upper = 1.0
spatially_uniform = true

[[friction.reports]]
at_m = 60
noise_std = 0.05

[estimation]
enabled = true

[sim]
road_length_m = 200
)";

std::string RunsCsv(const fasp::sim::Scenario& s, const fs::path& out, int runs) {
  fs::create_directories(out);
  fasp::sim::McOptions o;
  o.runs = runs;
  o.seed = 5;
  o.jobs = 2;
  o.progress = false;
  fasp::sim::RunMonteCarlo(s, o, out);
  return ReadFile(out / "runs.csv");
}

std::string MeasuredTruthErrorOf(const fs::path& scenario) {
  try {
    fasp::sim::LoadScenarioFile(scenario);
  } catch (const fasp::sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE(
    "a constant measured profile gives the runs and hit rate of the constant road a degenerate envelope "
    "samples") {
  const TempDir d("const");
  // Two constants: one below the bound the plan brakes with (hits), one above (none).
  for (const std::string mu : {"0.62", "0.9"}) {
    WriteFile(d / "mu.csv", "# constant road\ns_m,mu\n-50," + mu + "\n400," + mu + "\n");
    WriteFile(d / "profile.toml", kAeb + "\n[truth]\nprofile_csv = \"mu.csv\"\n");
    // truth.lower = truth.upper: a0 = 0, every sampled road is the constant mu.
    WriteFile(d / "uniform.toml", kAeb + "\n[truth]\nlower = " + mu + "\nupper = " + mu + "\n");
    const auto measured = fasp::sim::LoadScenarioFile(d / "profile.toml").base;
    const auto uniform = fasp::sim::LoadScenarioFile(d / "uniform.toml").base;
    REQUIRE(measured.MeasuredTruth());
    const std::string a = RunsCsv(measured, d / ("out-profile-" + mu), 8);
    const std::string b = RunsCsv(uniform, d / ("out-uniform-" + mu), 8);
    CHECK(a == b);
    // The runs differ among themselves (the sensors' noise is still drawn per run), so the
    // Monte Carlo goes over the other random inputs.
    std::set<std::string> impact;
    std::istringstream lines(a);
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line))
      impact.insert(line.substr(line.find(',', line.find(',') + 1) + 1));  // less index, seed
    CHECK(impact.size() > 1);
  }
}

TEST_CASE("run k drives profile k mod n of profiles_dir, in sorted name order") {
  const TempDir d("dir");
  fs::create_directories(d / "roads" / "sub");
  // Written out of order; read as a.csv, b.csv, c.csv. Other files are not read.
  WriteFile(d / "roads" / "c.csv", "s_m,mu\n0,0.3\n300,0.3\n");
  WriteFile(d / "roads" / "a.csv", "s_m,mu\n0,0.9\n100,0.5\n300,0.5\n");
  WriteFile(d / "roads" / "b.csv", "s_m,mu\n-10,0.7\n300,0.7\n");
  WriteFile(d / "roads" / "notes.txt", "not a profile\n");
  WriteFile(d / "roads" / "sub" / "d.csv", "s_m,mu\n0,0.1\n300,0.1\n");
  WriteFile(d / "s.toml", kAeb + "\n[truth]\nprofiles_dir = \"roads\"\n");
  const auto s = fasp::sim::LoadScenarioFile(d / "s.toml").base;
  REQUIRE(s.measured_truth->size() == 3);
  CHECK(fs::path(s.measured_truth->at(0).file).filename() == "a.csv");
  CHECK(fs::path(s.measured_truth->at(2).file).filename() == "c.csv");

  const fasp::gp::FrictionField field(s.friction);
  fasp::sim::ClosedLoop loop(s, field);
  const double expected_first[] = {0.9, 0.7, 0.3};
  for (int k = 0; k < 7; ++k) {
    const fasp::gp::FrictionProfile truth = loop.TruthOf(fasp::sim::MixSeed(5, k), k);
    CHECK(truth.At(0.0) == expected_first[k % 3]);
  }
  // Profile a.csv read on the sampler's grid: linear between its points, held beyond.
  const fasp::gp::FrictionProfile a = s.measured_truth->at(0).profile;
  const fasp::gp::FrictionProfile sampled = loop.SampleTruth(1);
  CHECK(a.start_m == sampled.start_m);
  CHECK(a.step_m == sampled.step_m);
  CHECK(a.mu.size() == sampled.mu.size());
  CHECK(a.At(-10.0) == 0.9);
  CHECK(a.At(50.0) == Approx(0.7).epsilon(1e-12));
  CHECK(a.At(25.0) == Approx(0.8).epsilon(1e-12));
  CHECK(a.At(150.0) == 0.5);

  // A batch: run k's true friction is that of profile k mod 3 (runs.csv true_mu_min).
  const std::vector<fasp::results::RunRecord> runs =
      fasp::results::ParseRunsCsv(RunsCsv(s, d / "out", 6), d / "out" / "runs.csv");
  REQUIRE(runs.size() == 6);
  const double expected_min[] = {0.5, 0.7, 0.3};
  for (int k = 0; k < 6; ++k) {
    CHECK(runs[k].run_index == k);
    CHECK(runs[k].metrics.true_mu_min == expected_min[k % 3]);
  }

  // Each file's content is part of the scenario's identity.
  const std::string hash = fasp::sim::ScenarioHash(s);
  WriteFile(d / "roads" / "b.csv", "s_m,mu\n-10,0.71\n300,0.71\n");
  CHECK(fasp::sim::ScenarioHash(fasp::sim::LoadScenarioFile(d / "s.toml").base) != hash);
}

TEST_CASE("a file without the measured-truth keys keeps its effective parameters") {
  const auto plain = fasp::sim::ParseScenario(kAeb, "x.toml").base;
  for (const auto& [key, value] : fasp::sim::EffectiveParameters(plain)) {
    CHECK(key.rfind("truth.", 0) != 0);
  }
  // A wrong prior on purpose lists the envelope only, as before the profile keys existed.
  const auto wrong = fasp::sim::ParseScenario(kAeb + "\n[truth]\nlower = 0.3\nupper = 0.5\n", "x.toml").base;
  std::vector<std::string> truth_keys;
  for (const auto& [key, value] : fasp::sim::EffectiveParameters(wrong)) {
    if (key.rfind("truth.", 0) == 0) truth_keys.push_back(key);
  }
  CHECK(truth_keys == std::vector<std::string>{"truth.lower", "truth.upper"});
}

TEST_CASE("bad measured profiles are errors naming the file, line, column and value") {
  const TempDir d("bad");
  WriteFile(d / "s.toml", kAeb + "\n[truth]\nprofile_csv = \"mu.csv\"\n");
  const std::string f = (d / "mu.csv").string();
  auto error_for = [&](const std::string& csv) {
    WriteFile(d / "mu.csv", csv);
    return MeasuredTruthErrorOf(d / "s.toml");
  };
  CHECK(error_for("s_m,mu\n0,0.5\n10,-0.2\n300,0.5\n") ==
        f + ":3:4: column 'mu': value -0.2 is out of range; allowed [0, 10)");
  CHECK(error_for("s_m,mu\n0,0.5\n10,0.5\n10,0.4\n300,0.5\n") ==
        f + ":4:1: column 's_m': value 10 is not greater than the previous point's 10 (line 3); s_m must "
            "increase strictly");
  CHECK(error_for("s_m,mu\n") == f + ": no points after the header (expected one `s_m,mu` per line)");
  CHECK(error_for("s,mu\n") == f + ":1:1: unknown column 's' in the header (expected s_m,mu)");
  CHECK(
      error_for("s_m,mu\n0,0.5\n150,0.5\n") ==
      f + ": the profile covers s in [0, 150] m; the runs need [0, 200] m (scenario.initial_position_m to + "
          "sim.road_length_m): extend the profile or shorten sim.road_length_m");
  WriteFile(d / "mu.csv", "s_m,mu\n0,0.5\n300,0.5\n");
  WriteFile(d / "both.toml", kAeb + "\n[truth]\nprofile_csv = \"mu.csv\"\nprofiles_dir = \".\"\n");
  CHECK(MeasuredTruthErrorOf(d / "both.toml")
            .find("key 'truth.profiles_dir': give truth.profile_csv or truth.profiles_dir, not both") !=
        std::string::npos);
  WriteFile(d / "envelope.toml", kAeb + "\n[truth]\nprofile_csv = \"mu.csv\"\nlower = 0.2\n");
  CHECK(MeasuredTruthErrorOf(d / "envelope.toml")
            .find("key 'truth.lower': an envelope of the truth has no use with a measured truth") !=
        std::string::npos);
  fs::create_directories(d / "empty");
  WriteFile(d / "empty.toml", kAeb + "\n[truth]\nprofiles_dir = \"empty\"\n");
  CHECK(MeasuredTruthErrorOf(d / "empty.toml")
            .find("key 'truth.profiles_dir': " + (d / "empty").string() + " holds no *.csv file") !=
        std::string::npos);
  WriteFile(d / "nodir.toml", kAeb + "\n[truth]\nprofiles_dir = \"nowhere\"\n");
  CHECK(MeasuredTruthErrorOf(d / "nodir.toml").find("key 'truth.profiles_dir': no such folder \"nowhere\"") !=
        std::string::npos);
}
