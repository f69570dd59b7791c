// Tests of the friction-work statistics (22)-(23) (gp::FrictionField::Work): the sweep
// against the closed form (47), the nonstationary quadrature against an independent
// brute-force double sum, the occlusion hold (held mean and amplitude, Matérn correlation
// kept), and the spatially uniform case.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "gp/matern_kernel.h"
#include "gp/work_integrals_internal.h"
#include "reference_field.h"

namespace gp = fasp::gp;
namespace ref = fasp::gp::reference;

namespace {

constexpr double kZ975 = 1.959963984540054;
constexpr double kG = 9.81;

// Nonstationary case: sigmoid narrowing of the envelope, a hard step, camera 0.6.
gp::FrictionModelOptions Nonstationary() {
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.6;
  o.envelope.upper = 1.0;
  o.envelope.steps.push_back({60.0, 3.0, 0.1, 0.3});
  o.envelope.steps.push_back({100.0, 0.0, 0.5, 0.9});
  o.length_scale_m = 15.0;
  o.camera.view_distance_m = 60.0;
  o.camera.confidence_at_view = 0.6;
  return o;
}

void CheckAgainstBruteForce(const gp::FrictionModelOptions& o, double ego, double from, double to,
                            double hold, double h, double rel_tol) {
  const gp::FrictionField field(o);
  const gp::WorkStats w = field.Work(from, to, ego, hold);
  const ref::Field rf{o, kZ975, ego};
  const ref::BruteWork b = ref::BruteForce(rf, from, to, hold, {}, h);
  INFO("interval [" << from << ", " << to << "], ego " << ego << ", hold " << hold);
  CHECK(w.mean_J_per_kg == Approx(kG * b.mean).epsilon(rel_tol));
  CHECK(w.std_J_per_kg == Approx(kG * std::sqrt(b.var)).epsilon(rel_tol));
}

}  // namespace

TEST_CASE("numerical sweep of (23) equals the closed form (47) for several L") {
  const double ell = 15.0, lambda = std::sqrt(3.0) / ell;
  const double a = 0.2 / kZ975;
  gp::internal::AmplitudeModel constant;
  constant.base = a;
  for (double length : {0.3, 5.0, 10.0, 30.0, 80.0, 400.0}) {
    INFO("L = " << length);
    const auto r = gp::internal::MaternSweep(constant, 3.0, 3.0 + length, lambda, +1, {}, {}, nullptr);
    const double closed = gp::StationaryWorkVariance(length, a, ell);
    CHECK(kG * kG * r.double_integral == Approx(closed).epsilon(1e-10));
    // Carried moments at the end: P = a(1 − e^{−λL})/λ, Q = a[1 − (1 + λL)e^{−λL}]/λ².
    const double x = lambda * length;
    CHECK(r.end.p == Approx(a * (1 - std::exp(-x)) / lambda).epsilon(1e-11));
    CHECK(r.end.q == Approx(a * (1 - (1 + x) * std::exp(-x)) / (lambda * lambda)).epsilon(1e-10));
  }
}

TEST_CASE("Work uses (47) for a stationary prior and agrees with brute force") {
  gp::FrictionModelOptions o;  // 0.6 .. 1.0, ℓ = 15, no camera degradation
  const gp::FrictionField field(o);
  for (double length : {5.0, 30.0, 80.0}) {
    const gp::WorkStats w = field.Work(50.0, 50.0 + length, 50.0);
    CHECK(w.mean_J_per_kg == Approx(kG * 0.8 * length).epsilon(1e-14));
    CHECK(w.std_J_per_kg ==
          Approx(std::sqrt(gp::StationaryWorkVariance(length, 0.2 / kZ975, 15.0))).epsilon(1e-13));
  }
  CheckAgainstBruteForce(o, 0.0, 10.0, 40.0, gp::kNoHold, 0.1, 1e-9);
}

TEST_CASE("nonstationary Work matches a brute-force double sum to 1e-9") {
  const gp::FrictionModelOptions o = Nonstationary();
  // Tails that start behind the ego, cross the end of the camera view (ego + 60), the
  // sigmoid at 60 m and the hard step at 100 m.
  CheckAgainstBruteForce(o, 10.0, 5.0, 130.0, gp::kNoHold, 0.1, 1e-9);
  CheckAgainstBruteForce(o, 10.0, 20.0, 25.0, gp::kNoHold, 0.05, 1e-9);
  CheckAgainstBruteForce(o, 40.0, 45.0, 95.0, gp::kNoHold, 0.1, 1e-9);
  // Sharp sigmoid (0.2 m) inside a long tail.
  gp::FrictionModelOptions sharp = o;
  sharp.envelope.steps[0].width_m = 0.2;
  CheckAgainstBruteForce(sharp, 0.0, 30.0, 90.0, gp::kNoHold, 0.02, 1e-9);
  // Short length scale (the brute-force reference itself is good to ~1e-8 here).
  gp::FrictionModelOptions short_ell = o;
  short_ell.length_scale_m = 2.0;
  CheckAgainstBruteForce(short_ell, 10.0, 5.0, 130.0, gp::kNoHold, 0.1, 3e-8);
}

TEST_CASE("occlusion hold: the held tail matches the brute-force held prior") {
  const gp::FrictionModelOptions o = Nonstationary();
  CheckAgainstBruteForce(o, 10.0, 20.0, 120.0, 75.0, 0.1, 1e-9);
  CheckAgainstBruteForce(o, 10.0, 20.0, 120.0, 15.0, 0.1, 1e-9);
  const gp::FrictionField field(o);
  // Hold beyond the interval: no effect.
  const gp::WorkStats none = field.Work(20.0, 80.0, 10.0);
  const gp::WorkStats far = field.Work(20.0, 80.0, 10.0, 500.0);
  CHECK(far.mean_J_per_kg == none.mean_J_per_kg);
  CHECK(far.std_J_per_kg == none.std_J_per_kg);
  gp::FrictionModelOptions st;
  CheckAgainstBruteForce(st, 0.0, 0.0, 50.0, 20.0, 0.1, 1e-9);
}

TEST_CASE("occlusion with a constant envelope ahead leaves the tail work unchanged") {
  // Snow ahead, no step and no camera degradation: what is held equals what is there.
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  const gp::FrictionField field(o);
  for (double hold : {130.0, 150.0, 200.0}) {
    const gp::WorkStats open = field.Work(130.0, 190.0, 120.0);
    const gp::WorkStats held = field.Work(130.0, 190.0, 120.0, hold);
    INFO("hold " << hold);
    CHECK(held.mean_J_per_kg == Approx(open.mean_J_per_kg).epsilon(1e-13));
    CHECK(held.std_J_per_kg == Approx(open.std_J_per_kg).epsilon(1e-12));
  }
}

TEST_CASE(
    "beyond a step the held tail has the Matérn std with the held amplitude, not the fully correlated one") {
  // Snow → ice at 175 m (5 m sigmoid), lead (hold) at 150 m still on snow; the tail lies
  // wholly beyond the lead.
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  o.envelope.steps.push_back({175.0, 5.0, 0.1, 0.3});
  const gp::FrictionField field(o);
  const double hold = 150.0, from = 155.0, to = 215.0, length = to - from;
  const gp::WorkStats w = field.Work(from, to, 130.0, hold);
  // Independent: half-width at 150 m from the sigmoid by hand (both bounds shift by −0.2,
  // so h = 0.1 everywhere), mean 0.4 − 0.2 σ(150), and the Matérn double integral
  // 2∫_0^L (L − r)(1 + λr)e^{−λr} dr by Simpson's rule.
  const double sig = 1.0 / (1.0 + std::exp(-(hold - 175.0) / 5.0));
  const double mean_h = 0.4 - 0.2 * sig, amp_h = 0.1 / kZ975;
  const double lambda = std::sqrt(3.0) / 15.0;
  const int cells = 20000;
  double sum = 0.0;
  for (int k = 0; k <= cells; ++k) {
    const double r = length * k / cells;
    const double f = (length - r) * (1.0 + lambda * r) * std::exp(-lambda * r);
    sum += (k == 0 || k == cells ? 1.0 : (k % 2 ? 4.0 : 2.0)) * f;
  }
  const double double_integral = 2.0 * sum * (length / cells) / 3.0;
  CHECK(w.mean_J_per_kg == Approx(kG * mean_h * length).epsilon(1e-12));
  CHECK(w.std_J_per_kg == Approx(kG * amp_h * std::sqrt(double_integral)).epsilon(1e-9));
  // The fully correlated reading (one value over the held part) is ~1.5× larger here.
  const double fully_correlated = kG * amp_h * length;
  CHECK(fully_correlated / w.std_J_per_kg > 1.3);
}

TEST_CASE("spatially uniform work std is g·∫a (fully correlated)") {
  gp::FrictionModelOptions o = Nonstationary();
  o.spatially_uniform = true;
  CheckAgainstBruteForce(o, 10.0, 5.0, 130.0, gp::kNoHold, 0.1, 1e-9);
  CheckAgainstBruteForce(o, 10.0, 5.0, 130.0, 70.0, 0.1, 1e-9);
  gp::FrictionModelOptions aeb;  // §IX: 0.6 .. 1.0, uniform
  aeb.spatially_uniform = true;
  const gp::WorkStats w = gp::FrictionField(aeb).Work(50.0, 80.0, 50.0);
  CHECK(w.mean_J_per_kg == Approx(kG * 0.8 * 30.0).epsilon(1e-14));
  CHECK(w.std_J_per_kg == Approx(kG * 0.2 / kZ975 * 30.0).epsilon(1e-14));
}

TEST_CASE("empty and reversed intervals give zero work") {
  const gp::FrictionField field(Nonstationary());
  CHECK(field.Work(10.0, 10.0, 0.0).std_J_per_kg == 0.0);
  CHECK(field.Work(10.0, 5.0, 0.0).mean_J_per_kg == 0.0);
  CHECK_THROWS_AS(field.Work(std::nan(""), 5.0, 0.0), std::invalid_argument);
}

TEST_CASE("forward and mirrored sweeps agree and record the moments of sub-intervals") {
  const gp::FrictionField field(Nonstationary());
  const gp::internal::AmplitudeModel a = field.PlanningAmplitudeModel(10.0);
  const double lambda = field.lambda_per_m();
  const std::vector<double> cut = {47.5};
  gp::internal::Moments fwd_rec[1], bwd_rec[1];
  const auto fwd = gp::internal::MaternSweep(a, 5.0, 130.0, lambda, +1, cut, cut, fwd_rec);
  const auto bwd = gp::internal::MaternSweep(a, 5.0, 130.0, lambda, -1, cut, cut, bwd_rec);
  CHECK(fwd.double_integral == Approx(bwd.double_integral).epsilon(1e-12));
  const auto left = gp::internal::MaternSweep(a, 5.0, 47.5, lambda, +1, {}, {}, nullptr);
  const auto right = gp::internal::MaternSweep(a, 47.5, 130.0, lambda, -1, {}, {}, nullptr);
  CHECK(fwd_rec[0].p == Approx(left.end.p).epsilon(1e-12));
  CHECK(fwd_rec[0].q == Approx(left.end.q).epsilon(1e-12));
  CHECK(bwd_rec[0].p == Approx(right.end.p).epsilon(1e-12));
  CHECK(bwd_rec[0].q == Approx(right.end.q).epsilon(1e-12));
}
