#include "sim/studies/random_roads.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "results/batch_kinds.h"
#include "sim/run/seeding.h"

namespace fasp::sim {
namespace {

constexpr double kG_mps2 = 9.81;

// SplitMix64 stream; uniforms from the top 53 bits (exact, library-independent).
class RoadStream {
 public:
  explicit RoadStream(std::uint64_t seed) : state_(seed) {}
  double Uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    return static_cast<double>(SplitMix64(state_) >> 11) * 0x1.0p-53;
  }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  bool Chance(double p) { return Uniform() < p; }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }

 private:
  std::uint64_t state_;
};

struct Envelope {
  const char* name;
  double lower, upper;
};

// Ice, snow, wet, damp, dry (the paper's §IX–§X and the suite's envelopes), plus a random one.
Envelope DrawEnvelope(RoadStream& s) {
  static constexpr Envelope kNamed[] = {{"ice", 0.1, 0.3}, {"snow", 0.2, 0.4}, {"packed snow", 0.3, 0.5},
                                        {"wet", 0.4, 0.7}, {"damp", 0.6, 1.0}, {"dry", 0.8, 1.1}};
  const int k = s.Index(7);
  if (k < 6) return kNamed[k];
  const double lower = s.Uniform(0.15, 0.9);
  return {"random", lower, lower + s.Uniform(0.1, 0.4)};
}

double Round(double x, double step) {
  return std::round(x / step) * step;
}

RandomRoad DrawRoad(std::uint64_t seed, int index) {
  RoadStream s(MixSeed(seed, static_cast<std::uint64_t>(index)));
  RandomRoad r;
  r.acc = s.Chance(0.25);
  const Envelope env = DrawEnvelope(s);
  r.lower = env.lower;
  r.upper = Round(env.upper, 0.01);
  r.lower = Round(r.lower, 0.01);
  r.spatially_uniform = s.Chance(0.25);
  r.length_scale_m = Round(std::exp(s.Uniform(std::log(3.0), std::log(150.0))), 0.1);

  // Transitions (Matérn roads only): none, one step, or a patch (two transitions).
  const double u_tr = s.Uniform();
  const int n_transitions = r.spatially_uniform ? 0 : (u_tr < 0.55 ? 0 : (u_tr < 0.8 ? 1 : 2));
  Envelope second{};
  if (n_transitions > 0) second = DrawEnvelope(s);
  const double mu_min = std::min(r.lower, n_transitions > 0 ? Round(second.lower, 0.01) : r.lower);

  r.camera = s.Chance(0.3);
  if (r.camera) {
    r.camera_view_m = Round(s.Uniform(30.0, 120.0), 1.0);
    r.camera_confidence = Round(s.Uniform(0.5, 0.95), 0.01);
  }

  double event_m = 0.0;  // where the friction matters most: the stop (AEB) or the lead's braking (ACC)
  std::ostringstream what;
  if (!r.acc) {
    const double stop_m = Round(s.Uniform(15.0, 70.0), 1.0);
    // Pre-braking speeds from 0.6 to 1.6 times the speed that stops within the distance at
    // the lower bound: from comfortable to a stop the planner must prepare for.
    const double v_stop = std::sqrt(2.0 * kG_mps2 * mu_min * stop_m);
    const double v0 = std::clamp(v_stop * s.Uniform(0.6, 1.6), 15.0 / 3.6, 140.0 / 3.6);
    r.initial_speed_kph = Round(3.6 * v0, 1.0);
    // The reference speed: mostly above what the stop allows at the upper bound, so that the
    // chance constraint, not the reference, sets the pre-braking speed (the case under test).
    const double v_stop_upper = std::sqrt(2.0 * kG_mps2 * r.upper * stop_m);
    const double ref_kph =
        s.Chance(0.7) ? 3.6 * v_stop_upper * s.Uniform(1.0, 1.5) : r.initial_speed_kph + s.Uniform(0.0, 25.0);
    r.ref_speed_kph = Round(std::clamp(ref_kph, r.initial_speed_kph, 150.0), 1.0);
    // Room to reach the stop's entry speed before it at half the lower bound.
    const double v_ref = r.ref_speed_kph / 3.6;
    r.braking_start_m = Round(30.0 + v_ref * v_ref / (kG_mps2 * mu_min), 1.0);
    r.stop_at_m = r.braking_start_m + stop_m;
    r.road_length_m = r.stop_at_m + 60.0;
    r.max_time_s = std::min(120.0, Round(20.0 + 3.0 * r.stop_at_m / v0, 1.0));
    event_m = r.braking_start_m;
    what << "AEB, " << r.initial_speed_kph << " km/h (ref " << r.ref_speed_kph << "), " << stop_m
         << " m stop";
  } else {
    // ACC: ego speed limited so that the gap the chance constraint needs at the lower bound
    // (v²/2gμ) stays within reach of a 40–120 m drop-back.
    const double v_cap = std::sqrt(2.0 * kG_mps2 * mu_min * s.Uniform(40.0, 120.0));
    const double v0 = std::clamp(std::min(s.Uniform(40.0, 110.0) / 3.6, v_cap), 20.0 / 3.6, 110.0 / 3.6);
    r.initial_speed_kph = Round(3.6 * v0, 1.0);
    r.ref_speed_kph = r.initial_speed_kph;
    r.lead_speed_kph = Round(std::max(15.0, r.initial_speed_kph - s.Uniform(5.0, 20.0)), 1.0);
    r.gap_m = Round(s.Uniform(25.0, 90.0), 1.0);
    r.lead_brake_at_m = Round(s.Uniform(150.0, 250.0), 1.0);
    const double vl = r.lead_speed_kph / 3.6;
    r.road_length_m = Round(r.lead_brake_at_m + r.gap_m + vl * vl / (2.0 * kG_mps2 * mu_min) + 100.0, 1.0);
    r.max_time_s = std::min(120.0, Round(20.0 + 2.0 * r.road_length_m / vl, 1.0));
    event_m = r.lead_brake_at_m;
    what << "ACC, ego " << r.initial_speed_kph << " km/h behind a " << r.lead_speed_kph << " km/h lead "
         << r.gap_m << " m ahead braking at " << r.lead_brake_at_m << " m";
  }

  if (n_transitions > 0) {
    const double at = Round(event_m + s.Uniform(-30.0, 40.0), 0.5);
    const double width = Round(s.Uniform(0.5, 5.0), 0.5);
    r.transitions.push_back({at, width, Round(second.lower, 0.01), Round(second.upper, 0.01)});
    if (n_transitions == 2) {
      r.transitions.push_back({Round(at + s.Uniform(3.0, 25.0), 0.5), width, r.lower, r.upper});
    }
  }

  char buf[64];
  const char* mode = results::ToString(r.acc ? results::Mode::kAcc : results::Mode::kAeb);
  std::snprintf(buf, sizeof buf, "road_%03d_%s_%s", index, mode, r.spatially_uniform ? "uniform" : "matern");
  r.stem = buf;
  std::ostringstream d;
  d << what.str() << "; " << env.name << ' ' << r.lower << "–" << r.upper;
  if (r.spatially_uniform) {
    d << ", one value per road";
  } else {
    d << ", Matérn ℓ = " << r.length_scale_m << " m";
  }
  if (n_transitions == 1) d << ", step to " << second.name << " at " << r.transitions[0].at_m << " m";
  if (n_transitions == 2) {
    d << ", " << second.name << " patch " << r.transitions[0].at_m << "–" << r.transitions[1].at_m << " m";
  }
  if (r.camera) d << ", camera " << 100 * r.camera_confidence << " % at " << r.camera_view_m << " m";
  r.description = d.str();
  return r;
}

}  // namespace

std::vector<RandomRoad> GenerateRandomRoads(int count, std::uint64_t seed) {
  std::vector<RandomRoad> roads;
  roads.reserve(static_cast<std::size_t>(std::max(0, count)));
  for (int i = 0; i < count; ++i) roads.push_back(DrawRoad(seed, i));
  return roads;
}

std::string RandomRoadToml(const RandomRoad& r, std::uint64_t seed) {
  std::ostringstream h;
  h << "# Random road " << r.stem << " (fasp calibrate --random-roads, road seed " << seed << "):\n"
    << "# " << r.description << ".\n"
    << "# Every value below is drawn by sim/studies/random_roads.cpp: assumptions of a test road, not of "
       "the\n"
    << "# paper (whose parameters are the defaults of the keys not written here).\n";
  return RoadScenarioToml(r, h.str());
}

std::string RoadScenarioToml(const RandomRoad& r, const std::string& header) {
  std::ostringstream o;
  o.precision(10);
  o << header << "\n"
    << "[scenario]\n"
    << "name = \"" << r.stem << "\"\n"
    << "description = \"" << r.description << "\"\n"
    << "mode = \"" << results::ToString(r.acc ? results::Mode::kAcc : results::Mode::kAeb) << "\"\n";
  if (!r.vehicle.empty()) o << "vehicle = \"" << r.vehicle << "\"\n";
  o << "initial_speed_kph = " << r.initial_speed_kph << "\n\n"
    << "[friction]\n"
    << "lower = " << r.lower << "\nupper = " << r.upper << "\n";
  if (r.spatially_uniform) {
    o << "spatially_uniform = true\n";
  } else {
    o << "length_scale_m = " << r.length_scale_m << "\n";
  }
  for (const RandomRoadTransition& t : r.transitions) {
    o << "[[friction.transitions]]\nat_m = " << t.at_m << "\nwidth_m = " << t.width_m
      << "\nlower = " << t.lower << "\nupper = " << t.upper << "\n";
  }
  if (r.camera) {
    o << "\n[camera]\nview_distance_m = " << r.camera_view_m
      << "\nconfidence_at_view = " << r.camera_confidence << "\n";
  }
  o << "\n[controller]\nref_speed_kph = " << r.ref_speed_kph << "\n";
  if (r.vehicle.empty()) {
    o << "# Assumption, as assets/calibration/base: k_d = ½ρ c_d A / m of the built-in vehicle.\n"
      << "drag_per_m = 2.46e-4\n";
  }  // a named vehicle: k_d defaults to its own ½ρ c_d A / m
  if (r.risk > 0.0) o << "risk = " << r.risk << "\n";
  if (!r.acc) {
    o << "\n[aeb]\nbraking_start_m = " << r.braking_start_m << "\nstop_at_m = " << r.stop_at_m
      << "\ncruise_stopping_distance_m = " << (r.stop_at_m - r.braking_start_m) << "\n";
  } else {
    o << "\n[acc]\ninitial_gap_m = " << r.gap_m << "\nlead_speed_kph = " << r.lead_speed_kph
      << "\nlead_brake_at_m = " << r.lead_brake_at_m << "\nlead_friction = \"upper\"\n";
  }
  o << "\n[sim]\nmax_time_s = " << r.max_time_s << "\nroad_length_m = " << r.road_length_m << "\n";
  if (r.risk > 0.0) return o.str();
  o << "\n[[sweep]]\nkey = \"controller.risk\"\nvalues = [0.01, 0.05, 0.10, 0.30]\n"
    << "labels = [\"risk 1 %\", \"risk 5 %\", \"risk 10 %\", \"risk 30 %\"]\n";
  return o.str();
}

}  // namespace fasp::sim
