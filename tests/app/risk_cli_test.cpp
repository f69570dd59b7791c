// `fasp risk` and `fasp gp` end to end on the paper's scenarios, and bad input.
#include <cmath>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "gp/normal.h"
#include "tests/support/cli_harness.h"

using fasp::testing::Asset;
using fasp::testing::RunFasp;
using fasp::testing::TempDir;

namespace {

nlohmann::json RiskJson(const std::string& args) {
  auto r = RunFasp("risk --scenario " + Asset("aeb_damp_asphalt.toml") + " " + args + " --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("fasp risk: the safe speed at 50 % satisfies (26) with the mean") {
  auto j = RiskJson("--speed-kph 60 --distance-m 30 --risk 0.5");
  REQUIRE(j.size() == 4);
  const double g = 9.81, vf = 5.0 / 3.6;
  // At ε = 50 %, z = 0: V0² = Vf² + 2 m_W, and m_W = g · 0.8 · 30 for the §IX road.
  CHECK(j["work_mean_J_per_kg"].get<double>() == Approx(g * 0.8 * 30.0).epsilon(1e-9));
  const double vmax = j["max_speed_kph"].get<double>() / 3.6;
  CHECK(vmax * vmax == Approx(vf * vf + 2.0 * j["work_mean_J_per_kg"].get<double>()).epsilon(1e-9));
  // Uniform friction: σ_W = g L a0 with a0 = 0.2 / z_0.975.
  CHECK(j["work_std_J_per_kg"].get<double>() ==
        Approx(g * 30.0 * 0.2 / fasp::gp::NormalQuantile(0.975)).epsilon(1e-9));
}

TEST_CASE("fasp risk: the risk at the safe speed returns ε (round trip)") {
  for (double eps : {0.01, 0.05, 0.10, 0.50, 0.90}) {
    auto j = RiskJson("--speed-kph 60 --distance-m 30 --risk " + std::to_string(eps));
    const double v_kph = j["max_speed_kph"].get<double>();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.15g", v_kph);
    auto back = RiskJson(std::string("--distance-m 30 --speed-kph ") + buf);
    CHECK(back["stopping_risk"].get<double>() == Approx(eps).epsilon(1e-7));
  }
}

TEST_CASE("fasp risk: infeasible safe speed is null") {
  // m − z_{1−ε} a0 < 0 (envelope 0.01–1.0 at ε = 0.1 %): no speed meets the risk.
  TempDir dir;
  auto f = dir.Write("wide.toml",
                     "[scenario]\nname = \"wide\"\nmode = \"aeb\"\ninitial_speed_kph = 50\n"
                     "[friction]\nlower = 0.01\nupper = 1.0\nspatially_uniform = true\n");
  auto r = RunFasp("risk --scenario " + f.string() + " --speed-kph 60 --distance-m 30 --risk 0.001 --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["max_speed_kph"].is_null());
  auto feasible = RiskJson("--speed-kph 60 --distance-m 30 --risk 0.001");
  CHECK(feasible["max_speed_kph"].is_number());
}

TEST_CASE("fasp risk: table output names the quantities") {
  auto r = RunFasp("risk --scenario " + Asset("aeb_damp_asphalt.toml") + " --speed-kph 70 --distance-m 30");
  REQUIRE(r.status == 0);
  CHECK(r.out.find("stopping risk") != std::string::npos);
  CHECK(r.out.find("safe speed") != std::string::npos);
}

TEST_CASE("fasp gp writes the friction field as CSV") {
  TempDir dir;
  auto csv = dir.path() / "field.csv";
  auto r = RunFasp("gp --scenario " + Asset("acc_snow_ice.toml") +
                   " --ego-m 50 --to-m 250 --step-m 0.5 --csv " + csv.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  std::string text = fasp::testing::ReadFile(csv);
  REQUIRE(text.rfind("s_m,mean,std,lower,upper\n", 0) == 0);
  // 501 data rows, mean drops from snow (0.4) to ice (0.2) across the step at 175 m.
  CHECK(std::count(text.begin(), text.end(), '\n') == 502);
  CHECK(text.find("\n50.000000,0.400000000,") != std::string::npos);
  CHECK(text.find("\n300.000000,0.200000000,") != std::string::npos);
}

TEST_CASE("fasp gp: a missing output directory is bad input") {
  auto r = RunFasp("gp --scenario " + Asset("acc_snow_ice.toml") + " --csv /nonexistent-dir/x.csv");
  CHECK(r.status == 2);
  CHECK(r.err.find("/nonexistent-dir") != std::string::npos);
}

TEST_CASE("fasp --help and --version") {
  auto h = RunFasp("--help");
  CHECK(h.status == 0);
  CHECK(h.out.find("risk") != std::string::npos);
  auto v = RunFasp("--version");
  CHECK(v.status == 0);
  CHECK(v.out.find("fasp ") != std::string::npos);
  auto rh = RunFasp("risk --help");
  CHECK(rh.status == 0);
  CHECK(rh.out.find("--distance-m") != std::string::npos);
  auto bad = RunFasp("no-such-command");
  CHECK(bad.status == 2);
}

TEST_CASE("fasp risk: the paper's 3 % example (70 km/h over 30 m) on a Matérn scenario") {
  // §IX: ~3 % stopping risk at 70 km/h over 30 m; reproduced with the Matérn-3/2 kernel
  // (ℓ = 15 m), not with the spatially uniform one (~5.7 %). See gp/stopping_risk_test.cpp.
  TempDir dir;
  auto f = dir.Write("matern.toml",
                     "[scenario]\nname = \"damp asphalt, Matérn\"\nmode = \"aeb\"\n"
                     "initial_speed_kph = 60\n[friction]\nlower = 0.6\nupper = 1.0\n"
                     "length_scale_m = 15.0\nspatially_uniform = false\n");
  auto r = RunFasp("risk --scenario " + f.string() + " --speed-kph 70 --distance-m 30 --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["work_std_J_per_kg"].get<double>() == Approx(24.9).margin(0.05));
  CHECK(j["stopping_risk"].get<double>() == Approx(0.029).margin(0.001));
  auto u = RiskJson("--speed-kph 70 --distance-m 30");
  CHECK(u["stopping_risk"].get<double>() == Approx(0.057).margin(0.001));
}
