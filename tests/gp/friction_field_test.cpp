// Tests of the GP prior (8)-(12), (14)-(15), the bounds (37)-(38) and the camera effect
// (gp/friction_field.h), plus option validation.
#include "gp/friction_field.h"

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "gp/normal.h"

namespace gp = fasp::gp;

namespace {

constexpr double kZ975 = 1.959963984540054;  // z_{0.975}

gp::FrictionModelOptions Acc(double confidence_at_view) {
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  o.envelope.steps.push_back({200.0, 5.0, 0.1, 0.3});
  o.camera.view_distance_m = 100.0;
  o.camera.confidence_at_view = confidence_at_view;
  return o;
}

}  // namespace

TEST_CASE("default friction options are valid") {
  CHECK_NOTHROW(gp::FrictionModelOptions{}.Validate());
  CHECK_NOTHROW(gp::FrictionField(gp::FrictionModelOptions{}));
}

TEST_CASE("prior mean, amplitude (10) and kernel (15) follow the envelopes") {
  const gp::FrictionField field(Acc(1.0));
  CHECK(field.PriorMean(50.0) == Approx(0.4));
  CHECK(field.PriorMean(400.0) == Approx(0.2));
  CHECK(field.PhysicalAmplitude(50.0) == Approx(0.1 / kZ975).epsilon(1e-14));
  CHECK(field.PlanningAmplitude(50.0, 0.0) == Approx(0.1 / kZ975).epsilon(1e-14));
  const double a = 0.1 / kZ975;
  CHECK(field.PriorCovariance(10.0, 25.0, 0.0) ==
        Approx(a * a * (1 + std::sqrt(3.0)) * std::exp(-std::sqrt(3.0))).epsilon(1e-13));
  // Bounds (37)-(38) with no observations: m ∓ z_{1−α} a.
  CHECK(field.Lower(50.0, 0.0, 0.025) == Approx(0.3).epsilon(1e-13));
  CHECK(field.Upper(50.0, 0.0, 0.025) == Approx(0.5).epsilon(1e-13));
  CHECK(field.Lower(50.0, 0.0, 0.1) == Approx(0.4 - gp::NormalQuantile(0.9) * a).epsilon(1e-13));
}

TEST_CASE("other confidence levels generalise (10) to z_{(1+c)/2}") {
  gp::FrictionModelOptions o = Acc(1.0);
  o.confidence_level = 0.9;
  const gp::FrictionField field(o);
  CHECK(field.PhysicalAmplitude(0.0) == Approx(0.1 / 1.6448536269514722).epsilon(1e-13));
}

TEST_CASE("spatially uniform prior is fully correlated (k0 = 1)") {
  gp::FrictionModelOptions o = Acc(1.0);
  o.spatially_uniform = true;
  const gp::FrictionField field(o);
  const double a = 0.1 / kZ975;
  CHECK(field.PriorCovariance(0.0, 150.0, 0.0) == Approx(a * a).epsilon(1e-14));
}

TEST_CASE("camera confidence (11)-(12) inflates the planning std ahead only") {
  const gp::FrictionField sharp(Acc(1.0)), blurred(Acc(0.6));
  const double ego = 20.0;
  gp::CameraConfidence cam{100.0, 0.6};
  CHECK(cam.At(-5.0) == 1.0);
  CHECK(cam.At(0.0) == 1.0);
  CHECK(cam.At(50.0) == Approx(0.8));
  CHECK(cam.At(100.0) == Approx(0.6));
  CHECK(cam.At(250.0) == Approx(0.6));
  // Behind and at the ego: unchanged.
  CHECK(blurred.PosteriorStd(10.0, ego) == Approx(sharp.PosteriorStd(10.0, ego)));
  CHECK(blurred.PosteriorStd(ego, ego) == Approx(sharp.PosteriorStd(ego, ego)));
  for (double ahead : {1.0, 30.0, 80.0, 150.0}) {
    const double s = ego + ahead;
    INFO("s = " << s);
    CHECK(blurred.PosteriorStd(s, ego) > sharp.PosteriorStd(s, ego));
    CHECK(blurred.PosteriorStd(s, ego) == Approx(sharp.PosteriorStd(s, ego) / cam.At(ahead)).epsilon(1e-13));
    CHECK(blurred.Lower(s, ego, 0.1) < sharp.Lower(s, ego, 0.1));
    CHECK(blurred.Upper(s, ego, 0.1) > sharp.Upper(s, ego, 0.1));
    CHECK(blurred.PosteriorMean(s, ego) == sharp.PosteriorMean(s, ego));
  }
  // Physical amplitude ignores the camera (§V-A: "affects only planning").
  CHECK(blurred.PhysicalAmplitude(90.0) == sharp.PhysicalAmplitude(90.0));
  // Work over a tail ahead: larger std, same mean.
  const gp::WorkStats ws = sharp.Work(30.0, 90.0, ego), wb = blurred.Work(30.0, 90.0, ego);
  CHECK(wb.std_J_per_kg > ws.std_J_per_kg);
  CHECK(wb.mean_J_per_kg == Approx(ws.mean_J_per_kg).epsilon(1e-14));
}

TEST_CASE("occlusion holds mean and amplitude at the lead and keeps the Matérn correlation") {
  const gp::FrictionField field(Acc(0.6));
  const double ego = 150.0, hold = 190.0;
  for (double s : {195.0, 230.0, 500.0}) {
    CHECK(field.PosteriorMean(s, ego, hold) == field.PosteriorMean(hold, ego));
    CHECK(field.PosteriorStd(s, ego, hold) == field.PosteriorStd(hold, ego));
    CHECK(field.Lower(s, ego, 0.1, hold) == field.Lower(hold, ego, 0.1));
  }
  CHECK(field.PosteriorMean(170.0, ego, hold) == field.PosteriorMean(170.0, ego));
  // Held amplitude, true distance: k = a(170) a(hold) k0(|400 − 170|), not k(170, hold).
  const double lambda = std::sqrt(3.0) / 15.0;
  const double r = lambda * (400.0 - 170.0);
  CHECK(field.PosteriorCovariance(170.0, 400.0, ego, hold) ==
        Approx(field.PlanningAmplitude(170.0, ego) * field.PlanningAmplitude(hold, ego) * (1.0 + r) *
               std::exp(-r))
            .epsilon(1e-13));
  const double r2 = lambda * (260.0 - 230.0);
  CHECK(field.PosteriorCovariance(230.0, 260.0, ego, hold) ==
        Approx(field.PosteriorStd(hold, ego) * field.PosteriorStd(hold, ego) * (1.0 + r2) * std::exp(-r2))
            .epsilon(1e-13));
}

TEST_CASE("option validation names the bad field") {
  gp::FrictionModelOptions o = Acc(1.0);
  o.length_scale_m = -15.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("length_scale_m = -15"));
  o = Acc(1.0);
  o.confidence_level = 1.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("confidence_level = 1"));
  o = Acc(1.0);
  o.camera.confidence_at_view = 0.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("camera.confidence_at_view = 0"));
  o = Acc(1.0);
  o.camera.view_distance_m = 0.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("camera.view_distance_m = 0"));
  o = Acc(1.0);
  o.observations.push_back({10.0, 0.4, 0.0});
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("observations[0].noise_std = 0"));
  o = Acc(1.0);
  o.envelope.steps.push_back({100.0, 1.0, 0.2, 0.4});
  CHECK_THROWS_WITH(o.Validate(),
                    "envelope.steps[1].at_m must be greater than "
                    "steps[0].at_m (100 <= 200)");
  CHECK_THROWS_AS(gp::FrictionField(o), std::invalid_argument);
  const gp::FrictionField field(Acc(1.0));
  CHECK_THROWS_WITH(field.Lower(0.0, 0.0, 1.5), Catch::Contains("risk = 1.5"));
  CHECK_THROWS_AS(field.Upper(0.0, 0.0, 0.0), std::invalid_argument);
}
