// Scenario files compose: `extends` chains give the same scenarios and the
// same Monte Carlo results as the copied files they replaced (kept in tests/sim/fixtures/),
// errors point at the file and line a value came from, and vehicle files change the plant.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "sim/batch/monte_carlo.h"
#include "sim/plant/vehicle_plant.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_schema.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;
using fasp::sim::LoadScenarioFile;
using fasp::sim::Scenario;
using fasp::sim::ScenarioError;
using fasp::testing::ReadFile;
using fasp::testing::TempDir;

namespace {

const std::string kSrc = FASP_SOURCE_DIR;

std::string ScenarioComposeErrorOf(const fs::path& p) {
  try {
    LoadScenarioFile(p);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

const std::string kAeb = R"([scenario]
name = "t"
mode = "aeb"
initial_speed_kph = 60
[friction]
lower = 0.6
upper = 1.0
spatially_uniform = true
)";

}  // namespace

TEST_CASE("a file with extends gives the same scenarios as the copied file it replaced") {
  for (const char* name :
       {"table1_aeb_risk", "table2_acc_factors", "table4_acc_baseline", "table4_rss_readings"}) {
    INFO(name);
    auto now = LoadScenarioFile(kSrc + "/assets/scenarios/" + name + ".toml");
    auto old = LoadScenarioFile(kSrc + "/tests/sim/fixtures/" + name + "_copied.toml");
    REQUIRE(now.combinations.size() == old.combinations.size());
    CHECK(now.combinations.size() > 1);
    for (size_t i = 0; i < now.combinations.size(); ++i) {
      CHECK(now.combinations[i].label == old.combinations[i].label);
      CHECK(fasp::sim::EffectiveParameters(now.combinations[i]) ==
            fasp::sim::EffectiveParameters(old.combinations[i]));
    }
    CHECK(now.base.source_files.size() >= 2);
  }
  // The calibration roads relied on the reader's former k_d default, 2.46e-4, which their
  // base now sets (the default is now the vehicle's exact ½ρc_dA/m): everything else equal.
  auto now = LoadScenarioFile(kSrc + "/assets/calibration/aeb_07_matern15_ice_patch_before_stop.toml");
  auto old = LoadScenarioFile(kSrc + "/tests/sim/fixtures/calibration_aeb_07_copied.toml");
  REQUIRE(now.combinations.size() == 4);
  for (size_t i = 0; i < 4; ++i) {
    CHECK(now.combinations[i].controller.drag_per_m == 2.46e-4);
    old.combinations[i].controller.drag_per_m = 2.46e-4;
    CHECK(fasp::sim::EffectiveParameters(now.combinations[i]) ==
          fasp::sim::EffectiveParameters(old.combinations[i]));
  }
}

TEST_CASE("a sweep file with extends gives byte-identical Monte Carlo results to its copied file") {
  TempDir dir("mc");
  for (const char* name : {"table1_aeb_risk", "table4_rss_readings"}) {
    INFO(name);
    auto now = LoadScenarioFile(kSrc + "/assets/scenarios/" + name + ".toml");
    auto old = LoadScenarioFile(kSrc + "/tests/sim/fixtures/" + name + "_copied.toml");
    REQUIRE(now.combinations.size() == old.combinations.size());
    fasp::sim::McOptions o;
    o.runs = 2;
    o.jobs = 1;
    o.progress = false;
    for (size_t i = 0; i < now.combinations.size(); ++i) {
      const fs::path a = dir.path() / name / ("now" + std::to_string(i));
      const fs::path b = dir.path() / name / ("old" + std::to_string(i));
      fs::create_directories(a);
      fs::create_directories(b);
      fasp::sim::RunMonteCarlo(now.combinations[i], o, a);
      fasp::sim::RunMonteCarlo(old.combinations[i], o, b);
      const std::string runs = ReadFile(a / "runs.csv");
      CHECK_FALSE(runs.empty());
      CHECK(runs == ReadFile(b / "runs.csv"));
      // summary.json differs only in the scenario's content hash (the texts differ).
      std::string sa = ReadFile(a / "summary.json"), sb = ReadFile(b / "summary.json");
      const std::string h = "\"scenario_hash\"";
      auto strip = [&](std::string s) {
        const size_t p = s.find(h);
        if (p != std::string::npos) s.erase(p, s.find('\n', p) - p);
        return s;
      };
      CHECK(strip(sa) == strip(sb));
    }
  }
}

TEST_CASE("the resolved text of a composed file does not depend on where the files are") {
  // The same files in two folders, one reached through a relative path with "..": the
  // resolved text (and so the results' scenario_hash) names them relative to the scenario.
  const std::string base =
      "[scenario]\nname = \"b\"\nmode = \"aeb\"\ninitial_speed_kph = 50\n"
      "[friction]\nlower = 0.6\nupper = 1.0\n";
  const std::string top = "extends = \"../bases/road.toml\"\n[scenario]\nname = \"top\"\n";
  TempDir a("where-a"), b("where-b");
  a.Write("bases/road.toml", base);
  b.Write("bases/road.toml", base);
  const fs::path fa = a.Write("runs/top.toml", top), fb = b.Write("runs/top.toml", top);
  struct Cwd {  // restored even when a load throws
    fs::path saved = fs::current_path();
    ~Cwd() { fs::current_path(saved); }
  };
  fasp::sim::ScenarioSet sb;
  {
    Cwd keep;
    fs::current_path(b.path());
    sb = LoadScenarioFile(fs::path("runs") / ".." / "runs" / "top.toml");
  }
  const auto sa = LoadScenarioFile(fa);
  CHECK(sa.base.source_text == sb.base.source_text);
  CHECK_THAT(sa.base.source_text,
             Catch::Contains("#   top.toml  ") && Catch::Contains("#   ../bases/road.toml  "));
  CHECK(sa.base.source_text.find(a.path().string()) == std::string::npos);
  CHECK(fasp::sim::ScenarioHash(sa.base) == fasp::sim::ScenarioHash(sb.base));
  // The same files spelled through "..": the same hash.
  const auto sc = LoadScenarioFile(a.path() / "bases" / ".." / "runs" / "top.toml");
  CHECK(fasp::sim::ScenarioHash(sc.base) == fasp::sim::ScenarioHash(sa.base));
  // A change in a base changes it.
  b.Write("bases/road.toml", base + "[controller]\nrisk = 0.05\n");
  CHECK(fasp::sim::ScenarioHash(LoadScenarioFile(fb).base) != fasp::sim::ScenarioHash(sa.base));
}

TEST_CASE("the resolved text of a composed file reads back to the same scenarios") {
  auto set = LoadScenarioFile(kSrc + "/assets/scenarios/table4_rss_readings.toml");
  const std::string& text = set.base.source_text;
  CHECK_THAT(text, Catch::StartsWith("# Resolved by fasp") && Catch::Contains("table4_acc_baseline.toml") &&
                       Catch::Contains("acc_snow_ice.toml"));
  CHECK(text.find("\nextends") == std::string::npos);
  auto again = fasp::sim::ParseScenario(text, "resolved.toml");
  REQUIRE(again.combinations.size() == set.combinations.size());
  for (size_t i = 0; i < set.combinations.size(); ++i) {
    CHECK(fasp::sim::EffectiveParameters(again.combinations[i]) ==
          fasp::sim::EffectiveParameters(set.combinations[i]));
  }
  // A file that uses no other file keeps its own text (and content hash).
  const std::string base = ReadFile(kSrc + "/assets/scenarios/acc_snow_ice.toml");
  CHECK(LoadScenarioFile(kSrc + "/assets/scenarios/acc_snow_ice.toml").base.source_text == base);
}

TEST_CASE("extends: chains merge tables key by key, arrays replace, errors point at the file") {
  TempDir dir("chain");
  dir.Write("base.toml", kAeb + "[controller]\nrisk = 0.2\nfull_braking_below_m = 12.0\n");
  dir.Write("sub/mid.toml", "extends = \"../base.toml\"\n[controller]\nrisk = 0.3\n");
  const fs::path top = dir.Write("sub/top.toml", "extends = \"mid.toml\"\n[aeb]\nstop_at_m = 90.0\n");
  auto s = LoadScenarioFile(top).base;
  CHECK(s.controller.risk == 0.3);                   // mid over base
  CHECK(s.controller.full_braking_below_m == 12.0);  // from base
  CHECK(s.aeb.stop_at_m == 90.0);                    // own
  CHECK(s.source_files.size() == 3);

  // A bad value in the base is reported at the base's file and line.
  dir.Write("base.toml", kAeb + "[controller]\nfull_braking_below_m = -1.0\n");
  std::string e = ScenarioComposeErrorOf(top);
  CHECK_THAT(e, Catch::Contains("base.toml:10:24") && Catch::Contains("controller.full_braking_below_m") &&
                    Catch::Contains("[0, inf)"));
  CHECK_THAT(e, !Catch::Contains("top.toml"));
  // Unknown key in the base: its file and line.
  dir.Write("base.toml", kAeb + "[controller]\nrisc = 0.1\n");
  CHECK_THAT(ScenarioComposeErrorOf(top), Catch::Contains("base.toml:10:1") &&
                                              Catch::Contains("controller.risc") &&
                                              Catch::Contains("unknown key"));
  // A rule between keys whose value came from the child points at the child.
  dir.Write("base.toml", kAeb);
  dir.Write("sub/top.toml", "extends = \"mid.toml\"\n[aeb]\nstop_at_m = 40.0\n");
  CHECK_THAT(ScenarioComposeErrorOf(top), Catch::Contains("top.toml:") && Catch::Contains("aeb.stop_at_m"));
}

TEST_CASE("extends: a cycle is an error with the chain printed") {
  TempDir dir("cycle");
  dir.Write("a.toml", "extends = \"b.toml\"\n" + kAeb);
  dir.Write("b.toml", "extends = \"c.toml\"\n");
  dir.Write("c.toml", "extends = \"a.toml\"\n");
  const std::string e = ScenarioComposeErrorOf(dir.path() / "a.toml");
  CHECK_THAT(e, Catch::Contains("c.toml:1:11") && Catch::Contains("extends cycle") &&
                    Catch::Contains("a.toml → ") && Catch::Contains("b.toml → ") &&
                    Catch::Contains("c.toml → "));
  dir.Write("self.toml", "extends = \"self.toml\"\n" + kAeb);
  CHECK_THAT(ScenarioComposeErrorOf(dir.path() / "self.toml"), Catch::Contains("extends cycle"));
}

TEST_CASE("extends: missing, non-file, non-string and invalid bases are errors at the extends key") {
  TempDir dir("missing");
  const fs::path f = dir.Write("f.toml", "# comment\nextends = \"nothere.toml\"\n" + kAeb);
  CHECK_THAT(ScenarioComposeErrorOf(f), Catch::Contains("f.toml:2:11") && Catch::Contains("key 'extends'") &&
                                            Catch::Contains("no such file \"nothere.toml\""));
  fs::create_directories(dir.path() / "adir");
  dir.Write("g.toml", "extends = \"adir\"\n" + kAeb);
  CHECK_THAT(ScenarioComposeErrorOf(dir.path() / "g.toml"),
             Catch::Contains("g.toml:1:11") && Catch::Contains("not a regular file"));
  dir.Write("h.toml", "extends = 3\n" + kAeb);
  CHECK_THAT(ScenarioComposeErrorOf(dir.path() / "h.toml"),
             Catch::Contains("h.toml:1:11") && Catch::Contains("expected a string"));
  dir.Write("bad.toml", "[controller\n");
  dir.Write("i.toml", "extends = \"bad.toml\"\n" + kAeb);
  CHECK_THAT(ScenarioComposeErrorOf(dir.path() / "i.toml"),
             Catch::Contains("bad.toml:1:") && Catch::Contains("not a valid TOML"));
}

TEST_CASE("the shipped SUV file repeats the built-in vehicle exactly") {
  TempDir dir("suv");
  const std::string text = kAeb;
  const std::string with =
      text.substr(0, text.find("[friction]")) + "vehicle = \"suv\"\n" + text.substr(text.find("[friction]"));
  fasp::sim::ReadOptions ro;
  ro.vehicle_dirs = {kSrc + "/assets/vehicles"};
  const Scenario s = fasp::sim::ParseScenario(with, (dir.path() / "x.toml").string(), ro).base;
  const Scenario d = fasp::sim::ParseScenario(kAeb, "x.toml").base;
  CHECK(s.vehicle_name == "suv");
  CHECK(fasp::sim::EffectiveParameters(s).size() == fasp::sim::EffectiveParameters(d).size());
  for (const auto& f : fasp::sim::schema::FindTable("vehicle")->fields) {
    INFO(f.key);
    CHECK(f.get(s) == f.get(d));
  }
  CHECK(s.controller.lag_s == d.controller.lag_s);
  CHECK(s.controller.drag_per_m == d.controller.drag_per_m);
}

TEST_CASE("vehicle files: names, paths, [vehicle] overrides and the prediction model's defaults") {
  TempDir dir("veh");
  const std::string head = kAeb.substr(0, kAeb.find("[friction]"));
  const std::string tail = kAeb.substr(kAeb.find("[friction]"));
  dir.Write("vehicles/heavy.toml",
            "[vehicle]\nmass_kg = 4000.0\nactuator_time_constant_s = 0.25\ndrag_area_m2 = 1.6\n");
  auto s = LoadScenarioFile(dir.Write("a.toml", head + "vehicle = \"heavy\"\n" + tail)).base;
  CHECK(s.vehicle.mass_kg == 4000.0);
  CHECK(s.vehicle.wheelbase_m == fasp::sim::VehicleParams{}.wheelbase_m);
  CHECK(s.controller.lag_s == 0.25);  // τ_av defaults to the vehicle's brake time constant
  CHECK(s.controller.drag_per_m == Approx(0.5 * 1.2 * 1.6 / 4000.0));
  // The scenario's [vehicle] keys override the file; explicit controller keys win.
  s = LoadScenarioFile(dir.Write("b.toml", head + "vehicle = \"vehicles/heavy.toml\"\n" + tail +
                                               "[vehicle]\nmass_kg = 3000.0\n[controller]\nlag_s = 0.15\n"))
          .base;
  CHECK(s.vehicle.mass_kg == 3000.0);
  CHECK(s.vehicle.actuator_time_constant_s == 0.25);
  CHECK(s.controller.lag_s == 0.15);
  // The shipped van, found from a file in assets/scenarios/ (../vehicles/).
  s = fasp::sim::ParseScenario(head + "vehicle = \"van\"\n" + tail, kSrc + "/assets/scenarios/inline.toml")
          .base;
  CHECK(s.vehicle.mass_kg == 3500.0);
  CHECK(s.controller.lag_s == 0.2);
  // Errors: unknown name (with where it looked), unknown key in the vehicle file (its line),
  // a bad value in the scenario's [vehicle] (the scenario's line), a rule between keys.
  CHECK_THAT(ScenarioComposeErrorOf(dir.Write("c.toml", head + "vehicle = \"tank\"\n" + tail)),
             Catch::Contains("c.toml:5:11") && Catch::Contains("no vehicle \"tank\"") &&
                 Catch::Contains("vehicles/tank.toml"));
  dir.Write("vehicles/typo.toml", "[vehicle]\nmass_kg = 2000.0\nmas_kg = 1.0\n");
  CHECK_THAT(ScenarioComposeErrorOf(dir.Write("d.toml", head + "vehicle = \"typo\"\n" + tail)),
             Catch::Contains("typo.toml:3:1") && Catch::Contains("vehicle.mas_kg") &&
                 Catch::Contains("unknown key"));
  CHECK_THAT(ScenarioComposeErrorOf(dir.Write("e.toml", kAeb + "[vehicle]\nmass_kg = -5\n")),
             Catch::Contains("e.toml:10:11") && Catch::Contains("vehicle.mass_kg") &&
                 Catch::Contains("[100, 60000]"));
  CHECK_THAT(
      ScenarioComposeErrorOf(dir.Write("f.toml", kAeb + "[vehicle]\ncog_to_front_axle_m = 3.0\n")),
      Catch::Contains("vehicle.cog_to_front_axle_m") && Catch::Contains("(0, 2.702), and `< wheelbase_m`"));
  // A vehicle file may extend another one (relative to itself).
  dir.Write("vehicles/heavier.toml", "extends = \"heavy.toml\"\n[vehicle]\ncog_height_m = 1.1\n");
  s = LoadScenarioFile(dir.Write("v.toml", head + "vehicle = \"heavier\"\n" + tail)).base;
  CHECK(s.vehicle.cog_height_m == 1.1);
  CHECK(s.vehicle.mass_kg == 4000.0);
  CHECK(s.source_files.size() == 3);
  dir.Write("vehicles/nov.toml", "mass_kg = 2000.0\n");
  CHECK_THAT(ScenarioComposeErrorOf(dir.Write("g.toml", head + "vehicle = \"nov\"\n" + tail)),
             Catch::Contains("nov.toml:1:1") && Catch::Contains("unknown key"));
  // A slow brake actuator gives the MPC a lag default that passes the RK4 bound; a too fast
  // one is refused at controller.lag_s, naming where the default came from.
  dir.Write("vehicles/fast.toml", "[vehicle]\nactuator_time_constant_s = 0.05\n");
  CHECK_THAT(ScenarioComposeErrorOf(dir.Write("h.toml", head + "vehicle = \"fast\"\n" + tail)),
             Catch::Contains("controller.lag_s") && Catch::Contains("vehicle.actuator_time_constant_s"));
}

TEST_CASE("a sweep over the vehicle gives one scenario per vehicle file") {
  auto set = fasp::sim::ParseScenario(
      kAeb + "[[sweep]]\nkey = \"scenario.vehicle\"\nvalues = [\"suv\", \"sedan\", \"van\"]\n",
      kSrc + "/assets/scenarios/inline.toml");
  REQUIRE(set.combinations.size() == 3);
  CHECK(set.combinations[0].vehicle.mass_kg == 2100.0);
  CHECK(set.combinations[1].vehicle.mass_kg == 1850.0);
  CHECK(set.combinations[2].vehicle.mass_kg == 3500.0);
  CHECK(set.combinations[2].label == "vehicle van");
  // Every vehicle file is named (with its hash) in the resolved text.
  CHECK_THAT(set.base.source_text, Catch::Contains("van.toml") && Catch::Contains("sedan.toml"));
}

TEST_CASE("a heavier vehicle needs longer to stop at the same command") {
  // Same brakes (the built-in torques), 4 t instead of 2.1 t: the brake torque limit
  // (8 + 4 kN m at r = 0.35 m, 34.3 kN) caps the deceleration at 8.6 m/s² < the 9 m/s²
  // commanded, while the SUV delivers the command.
  TempDir dir("stop");
  auto stop = [](const fasp::sim::VehicleParams& p) {
    fasp::sim::VehiclePlant plant(p);
    const fasp::gp::FrictionProfile road{-100.0, 1.0, std::vector<double>(400, 1.0)};
    plant.Reset(0.0, 20.0);
    for (int i = 0; i < 20000 && plant.speed_mps() > 0.01; ++i) plant.Step(-9.0, 1e-3, road);
    return plant.position_m();
  };
  const Scenario suv = fasp::sim::ParseScenario(kAeb, "x.toml").base;
  const Scenario heavy = LoadScenarioFile(dir.Write("h.toml", kAeb + "[vehicle]\nmass_kg = 4000.0\n")).base;
  const double d_suv = stop(suv.vehicle), d_heavy = stop(heavy.vehicle);
  // The SUV stops in about v²/(2·9) plus the lag distance (0.15 s · 20 m/s): 22.2 + 3 m.
  CHECK(d_suv == Approx(400.0 / 18.0 + 3.0).margin(2.0));
  // The heavy one at most 34.3 kN / 4000 kg (plus drag): at least v²/(2·8.6).
  CHECK(d_heavy > 400.0 / (2.0 * (34286.0 / 4000.0 + 0.1)));
  CHECK(d_heavy > d_suv + 1.0);
}

TEST_CASE("the closed loop runs on the scenario's vehicle") {
  auto run = [](const std::string& extra) {
    const Scenario s = fasp::sim::ParseScenario(kAeb + extra, kSrc + "/assets/scenarios/inline.toml").base;
    const fasp::gp::FrictionField field(s.friction);
    fasp::sim::ClosedLoop loop(s, field);
    fasp::sim::RunOptions o;
    o.keep_log = false;
    o.keep_plans = false;
    return loop.Run(fasp::sim::MixSeed(1, 0), 0, o).metrics;
  };
  const auto suv = run("");
  const auto suv_file = run("[vehicle]\nmass_kg = 2100.0\n");
  const auto van = run("[vehicle]\nmass_kg = 3500.0\ncog_height_m = 0.95\n");
  CHECK(suv.pre_braking_speed_mps == suv_file.pre_braking_speed_mps);
  CHECK(suv.rms_jerk_mps3 == suv_file.rms_jerk_mps3);
  CHECK(van.rms_jerk_mps3 != suv.rms_jerk_mps3);
}
