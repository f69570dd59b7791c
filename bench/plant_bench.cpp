// Cost of one step of the evaluation plant (paper §II-C) and of the lead vehicle (§X,
// model (3)). A 1,000-run Monte Carlo does ~10^7 plant steps, so the target is
// < 0.3 µs per plant step. Each benchmark iteration is one Step; the state is reset
// periodically so that the mix of regimes (ABS braking, tracking, standstill) stays fixed.
#include <vector>

#include <benchmark/benchmark.h>

#include "sim/plant/lead_vehicle.h"
#include "sim/plant/vehicle_plant.h"

namespace {

using fasp::gp::FrictionProfile;

// A realistic profile: 0.5 m grid over 400 m (what the closed loop samples from).
FrictionProfile Profile(double mean) {
  FrictionProfile p;
  p.start_m = -50.0;
  p.step_m = 0.5;
  for (int i = 0; i < 900; ++i) p.mu.push_back(mean + 0.05 * ((i * 7919) % 13 - 6) / 6.0);
  return p;
}

// One cycle: 2 s tracking −3 m/s² then full braking (ABS) to standstill and 1 s stopped.
void BM_PlantStepBrakingCycle(benchmark::State& state) {
  const FrictionProfile mu = Profile(0.6);
  fasp::sim::VehiclePlant plant{fasp::sim::VehicleParams{}};
  plant.Reset(0.0, 60.0 / 3.6);
  double stopped_s = 0.0;
  for (auto _ : state) {
    const double command = plant.time_s() < 2.0 ? -3.0 : -15.0;
    plant.Step(command, 1e-3, mu);
    if (plant.speed_mps() < 1e-3) stopped_s += 1e-3;
    if (stopped_s > 1.0) {
      plant.Reset(0.0, 60.0 / 3.6);
      stopped_s = 0.0;
    }
    benchmark::DoNotOptimize(plant.position_m());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantStepBrakingCycle);

// Cruise with a small drive demand (TCS off, no braking).
void BM_PlantStepCruise(benchmark::State& state) {
  const FrictionProfile mu = Profile(0.8);
  fasp::sim::VehiclePlant plant{fasp::sim::VehicleParams{}};
  plant.Reset(0.0, 70.0 / 3.6);
  const double hold = plant.params().drag_per_m() * (70.0 / 3.6) * (70.0 / 3.6);
  for (auto _ : state) {
    plant.Step(hold, 1e-3, mu);
    if (plant.position_m() > 300.0) plant.Reset(0.0, 70.0 / 3.6);
    benchmark::DoNotOptimize(plant.speed_mps());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantStepCruise);

void BM_LeadStep(benchmark::State& state) {
  const FrictionProfile mu = Profile(0.3);
  fasp::sim::LeadVehicle lead{fasp::sim::LeadVehicleParams{}};
  lead.Reset(100.0, 60.0 / 3.6);
  for (auto _ : state) {
    lead.Step(1e-3, mu);
    if (lead.time_s() > 20.0) lead.Reset(100.0, 60.0 / 3.6);
    benchmark::DoNotOptimize(lead.position_m());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LeadStep);

}  // namespace

BENCHMARK_MAIN();
