// controller.lag_s against the RK4 steps of the lag mode of (3): the
// stability limit itself, checked independently, and the scenario reader refusing a τ_av
// below it with the reason at controller.lag_s (exit 2 in the CLI), for the MPC's step
// over δs at V_f and for the lead vehicle's step over plant_step_s in ACC.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "controller/mpc_problem.h"
#include "sim/plant/lead_vehicle.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

namespace fc = fasp::controller;
using fasp::sim::ParseScenario;
using fasp::sim::ScenarioError;

namespace {

double Rk4Factor(double z) {
  return 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
}

std::string LagBoundErrorOf(const std::string& text, const std::string& name = "x.toml") {
  try {
    ParseScenario(text, name);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string Shipped(const std::string& name) {
  return fasp::testing::ReadFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + name);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("RK4's real stability limit: |R(z)| = 1 there, damped above, amplifying below") {
  const double zc = -fc::kRk4StabilityLimit;
  CHECK(Rk4Factor(zc) == Approx(1.0).epsilon(1e-14));
  CHECK(Rk4Factor(zc * (1.0 - 1e-6)) < 1.0);
  CHECK(Rk4Factor(zc * (1.0 + 1e-6)) > 1.0);
  for (double z = -0.01; z > zc; z -= 0.01) CHECK(std::abs(Rk4Factor(z)) <= 1.0);
  // The MPC's own step (Rk4Step, (6) with f from (3)) on the lag mode at speed V, with no
  // drag and a command equal to zero: a_{i+1}/a_i against the bound, at V where the
  // speed barely changes over δs (a small acceleration).
  fc::MpcProblem p;
  p.step_m = 0.5;
  p.drag_per_m = 0.0;
  const double v = 10.0, a0 = 1e-6;
  for (double f : {0.999, 1.001}) {
    p.lag_s = f * fc::MinStableLagS(p.step_m, v);
    double vn = 0.0, an = 0.0;
    fc::Rk4Step(p, v, a0, 0.0, &vn, &an);
    INFO("lag factor " << f << " a ratio " << an / a0);
    if (f > 1.0)
      CHECK(std::abs(an / a0) < 1.0);
    else
      CHECK(std::abs(an / a0) > 1.0);
  }
}

TEST_CASE(
    "the shipped scenarios respect the lag bound, lag_s = 0.00015 (issue 13) is refused with the reason") {
  for (const char* f : {"aeb_damp_asphalt.toml", "acc_snow_ice.toml", "table1_aeb_risk.toml",
                        "table2_acc_factors.toml", "table4_acc_baseline.toml"}) {
    INFO(f);
    // (the sweep files extend a base next to them: parse them under their own path)
    CHECK(LagBoundErrorOf(Shipped(f), std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + f).empty());
  }
  const std::string acc = Shipped("acc_snow_ice.toml");
  const std::string bad = Replace(acc, "lag_s = 0.15 ", "lag_s = 0.00015 ");
  const std::string e = LagBoundErrorOf(bad);
  INFO(e);
  CHECK_THAT(e, Catch::Contains("x.toml:"));
  CHECK_THAT(e, Catch::Contains("key 'controller.lag_s'"));
  CHECK_THAT(e, Catch::Contains("0.00015"));
  CHECK_THAT(e, Catch::Contains("RK4"));
  CHECK_THAT(e, Catch::Contains("0.129 s"));  // δs/(2.785 V_f) = 0.5/(2.785 · 1.389)
  // Just above and below the MPC bound.
  const double min_lag = fc::MinStableLagS(0.5, 5.0 / 3.6);
  CHECK(min_lag == Approx(0.5 / (2.785293563405282 * 5.0 / 3.6)));
  char above[64], below[64];
  std::snprintf(above, sizeof above, "lag_s = %.6f ", min_lag * 1.001);
  std::snprintf(below, sizeof below, "lag_s = %.6f ", min_lag * 0.999);
  CHECK(LagBoundErrorOf(Replace(acc, "lag_s = 0.15 ", above)).empty());
  CHECK_THAT(LagBoundErrorOf(Replace(acc, "lag_s = 0.15 ", below)), Catch::Contains("controller.lag_s"));
  // More intervals lower the MPC bound; then the lead's bound over plant_step_s decides.
  std::string fine = Replace(acc, "intervals = 20 ", "intervals = 400 ");
  fine = Replace(fine, "horizon_m = 10.0 ", "horizon_m = 0.5 ");  // MPC bound 0.32 ms
  CHECK(LagBoundErrorOf(Replace(fine, "lag_s = 0.15 ", "lag_s = 0.001 ")).empty());
  const std::string lead = LagBoundErrorOf(Replace(fine, "lag_s = 0.15 ", "lag_s = 0.00034 "));
  CHECK_THAT(lead, Catch::Contains("lead vehicle"));
  CHECK_THAT(lead, Catch::Contains("plant_step_s"));
  // The RSS baseline has no MPC: only the lead's bound applies.
  std::string rss = Replace(acc, "kind = \"mpc\"", "kind = \"rss_baseline\"");
  CHECK(LagBoundErrorOf(Replace(rss, "lag_s = 0.15 ", "lag_s = 0.001 ")).empty());
  // In AEB there is no lead: only the MPC's bound.
  const std::string aeb = Shipped("aeb_damp_asphalt.toml");
  CHECK_THAT(LagBoundErrorOf(Replace(aeb, "lag_s = 0.15 ", "lag_s = 0.1 ")), Catch::Contains("V_f"));
}

TEST_CASE("the lead's RK4 in time diverges below plant_step_s/2.785 and not above (why the bound exists)") {
  fasp::gp::FrictionProfile road;
  road.start_m = 0.0;
  road.step_m = 1.0;
  road.mu.assign(400, 0.4);
  for (double f : {0.9, 1.1}) {
    fasp::sim::LeadVehicleParams lp;
    lp.tau_av_s = f * fc::MinStableLagS(1e-3);
    lp.brake_at_m = 100.0;
    fasp::sim::LeadVehicle lead(lp);
    lead.Reset(99.0, 15.0);
    for (int k = 0; k < 2000; ++k) lead.Step(1e-3, road);
    INFO("lag factor " << f << " speed " << lead.speed_mps());
    if (f < 1.0)
      CHECK_FALSE((std::isfinite(lead.speed_mps()) && std::abs(lead.speed_mps()) < 100.0));
    else
      CHECK((std::isfinite(lead.speed_mps()) && lead.speed_mps() >= 0.0 && lead.speed_mps() < 15.0));
  }
}
